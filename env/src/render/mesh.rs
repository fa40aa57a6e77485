//! Triangle meshes of collider shapes, tessellated once per shape.

use std::collections::HashMap;
use std::sync::Arc;

use rapier3d::parry::shape::{ConvexPolyhedron, Shape, TypedShape};
use rapier3d::prelude::SharedShape;

use crate::lathe_hull::LatheHull;
use crate::math::{Vec3, from_pose, from_vector};

/// A shape's surface as triangles, in the shape's own frame, m.
#[derive(Debug, Clone, Default)]
pub(crate) struct Mesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    fn from_parts<V: Copy>(vertices: Vec<V>, triangles: Vec<[u32; 3]>, to: impl Fn(V) -> Vec3) -> Self {
        Self {
            positions: vertices.into_iter().map(to).collect(),
            triangles,
        }
    }

    fn append(&mut self, other: Mesh, place: impl Fn(&Vec3) -> Vec3) {
        let offset = u32::try_from(self.positions.len()).expect("a mesh of fewer than 2^32 vertices");
        self.positions.extend(other.positions.iter().map(place));
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
        );
    }
}

/// Subdivisions of round shapes: 24 around (the bottle's own lathe has 24 to 32 segments).
const AROUND: u32 = 24;

fn hull_mesh(hull: &ConvexPolyhedron) -> Mesh {
    let (v, t) = hull.to_trimesh();
    Mesh::from_parts(v, t, |p| Vec3::new(p.x, p.y, p.z))
}

/// The mesh of `shape`; an unknown shape with a support map becomes the hull of its support
/// points in 162 directions, any other unknown shape nothing.
pub(crate) fn tessellate(shape: &dyn Shape) -> Mesh {
    let v = |p: rapier3d::math::Vector| from_vector(p);
    match shape.as_typed_shape() {
        TypedShape::Cuboid(c) => {
            let (vs, t) = c.to_trimesh();
            Mesh::from_parts(vs, t, v)
        }
        TypedShape::RoundCuboid(c) => {
            let (vs, t) = c.inner_shape.to_trimesh();
            Mesh::from_parts(vs, t, v)
        }
        TypedShape::Ball(b) => {
            let (vs, t) = b.to_trimesh(AROUND, AROUND / 2);
            Mesh::from_parts(vs, t, |p| Vec3::new(p.x, p.y, p.z))
        }
        TypedShape::Capsule(c) => {
            let (vs, t) = c.to_trimesh(AROUND, AROUND / 2);
            Mesh::from_parts(vs, t, |p| Vec3::new(p.x, p.y, p.z))
        }
        TypedShape::Cylinder(c) => {
            let (vs, t) = c.to_trimesh(AROUND);
            Mesh::from_parts(vs, t, v)
        }
        TypedShape::RoundCylinder(c) => {
            let (vs, t) = c.inner_shape.to_trimesh(AROUND);
            Mesh::from_parts(vs, t, v)
        }
        TypedShape::Cone(c) => {
            let (vs, t) = c.to_trimesh(AROUND);
            Mesh::from_parts(vs, t, v)
        }
        TypedShape::ConvexPolyhedron(h) => hull_mesh(h),
        TypedShape::RoundConvexPolyhedron(h) => hull_mesh(&h.inner_shape),
        TypedShape::TriMesh(m) => Mesh::from_parts(m.vertices().to_vec(), m.indices().to_vec(), v),
        TypedShape::Compound(c) => {
            let mut out = Mesh::default();
            for (pose, part) in c.shapes() {
                let at = from_pose(pose);
                out.append(tessellate(part.as_ref()), |p| (at * nalgebra::Point3::from(*p)).coords);
            }
            out
        }
        TypedShape::Custom(s) => match s.as_shape::<LatheHull>() {
            Some(lathe) => hull_mesh(lathe.hull()),
            None => support_hull(shape),
        },
        _ => support_hull(shape),
    }
}

/// The hull of a support-mapped shape's support points in the 162 vertex directions of a twice
/// subdivided icosahedron.
fn support_hull(shape: &dyn Shape) -> Mesh {
    let Some(map) = shape.as_support_map() else {
        return Mesh::default();
    };
    let (dirs, _) = rapier3d::parry::shape::Ball::new(1.0).to_trimesh(18, 9);
    let points: Vec<_> = dirs.iter().map(|d| map.local_support_point(*d)).collect();
    ConvexPolyhedron::from_convex_hull(&points).map_or_else(Mesh::default, |h| hull_mesh(&h))
}

/// Meshes by shape, so that each shape is tessellated once however many frames show it. The
/// cache holds a clone of each shape it has seen, so no key (the shape's address) can come back
/// as another shape's.
#[derive(Default)]
pub(crate) struct MeshCache {
    meshes: HashMap<usize, (SharedShape, Arc<Mesh>)>,
}

/// A shape's identity: its address, shared by every copy of a world the shape is in (a world
/// clone shares its shapes), stable while anything holds the shape.
pub(crate) fn shape_key(shape: &SharedShape) -> usize {
    Arc::as_ptr(&shape.0).cast::<()>() as usize
}

impl MeshCache {
    pub(crate) fn get(&mut self, shape: &SharedShape) -> Arc<Mesh> {
        let key = shape_key(shape);
        let (_, mesh) = self
            .meshes
            .entry(key)
            .or_insert_with(|| (shape.clone(), Arc::new(tessellate(shape.as_ref()))));
        Arc::clone(mesh)
    }
}
