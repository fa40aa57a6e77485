use super::*;

use std::path::PathBuf;

/// A fresh folder under the system temp dir; figures never land in the repository.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("bottlegym-figures-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        // Set BOTTLEGYM_KEEP_TEST_FIGURES to look at the images after a run.
        if std::env::var_os("BOTTLEGYM_KEEP_TEST_FIGURES").is_none() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// One pixel's red, green and blue.
type Rgb = [u8; 3];

/// A figure read back: 8-bit RGB rows, top row first.
struct RgbImage {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl RgbImage {
    fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn get_pixel(&self, x: u32, y: u32) -> &Rgb {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside {:?}",
            self.dimensions()
        );
        let at = 3 * (y as usize * self.width as usize + x as usize);
        self.rgb[at..at + 3].try_into().unwrap()
    }

    /// Every pixel with its column and row.
    fn enumerate_pixels(&self) -> impl Iterator<Item = (u32, u32, &Rgb)> {
        (0..self.height).flat_map(move |y| (0..self.width).map(move |x| (x, y, self.get_pixel(x, y))))
    }
}

fn load(path: &Path) -> RgbImage {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut rgb = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut rgb).unwrap();
    assert_eq!(
        (frame.color_type, frame.bit_depth),
        (png::ColorType::Rgb, png::BitDepth::Eight)
    );
    rgb.truncate(frame.buffer_size());
    RgbImage {
        width: frame.width,
        height: frame.height,
        rgb,
    }
}

/// A Pick-Up-like lattice, heights in metres against angles in degrees, and x + y on it,
/// normalised: minimum at the first lattice point, maximum at the last.
fn ramp_on_lattice() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let xs: Vec<f64> = (0..12).map(|i| -0.01 + 0.0025 * f64::from(i)).collect();
    let ys: Vec<f64> = (0..13).map(|i| -30.0 + 5.0 * f64::from(i)).collect();
    let mut values = Vec::new();
    for &x in &xs {
        for &y in &ys {
            values.push((x - xs[0]) / (xs[xs.len() - 1] - xs[0]) + (y - ys[0]) / 60.0);
        }
    }
    (xs, ys, values)
}

#[test]
fn known_function_puts_colour_map_ends_at_its_extremes() {
    let dir = Scratch::new("known");
    let (xs, ys, values) = ramp_on_lattice();
    let map = Heatmap::new("x + y", ("Hpu [m]", &xs), ("Φpu [°]", &ys), ("success rate", &values));
    let path = dir.file("ramp.png");
    let geometry = draw_heatmap_geometry(&path, &map).unwrap();
    let img = load(&path);
    assert_eq!(img.dimensions(), FIGURE_SIZE);

    let (lo_x, lo_y) = geometry.pixel(xs[0], ys[0]);
    let (hi_x, hi_y) = geometry.pixel(xs[11], ys[12]);
    assert!(hi_x > lo_x && hi_y < lo_y, "max cell not up and right of min cell");
    let min_px = *img.get_pixel(lo_x, lo_y);
    let max_px = *img.get_pixel(hi_x, hi_y);
    assert_ne!(min_px, max_px);
    assert_eq!(min_px, viridis(0.0));
    assert_eq!(max_px, viridis(1.0));
    // The centre of the lattice sits at the middle of the range.
    let (mid_x, mid_y) = geometry.pixel(xs[6], ys[6]);
    let t = (values[6 * 13 + 6] - 0.0) / 2.0;
    assert_eq!(*img.get_pixel(mid_x, mid_y), viridis(t));

    // The colour bar runs from the dark end at the bottom to the bright end at the top.
    let bar_x = (geometry.bar_x_px.start + geometry.bar_x_px.end) as u32 / 2;
    let top = *img.get_pixel(bar_x, geometry.bar_y_px.start as u32 + 1);
    let bottom = *img.get_pixel(bar_x, geometry.bar_y_px.end as u32 - 2);
    let close = |a: Rgb, b: [u8; 3]| (0..3).all(|c| a[c].abs_diff(b[c]) <= 6);
    assert!(close(top, viridis(1.0)), "bar top {top:?}");
    assert!(close(bottom, viridis(0.0)), "bar bottom {bottom:?}");

    // Text (title, ticks, labels) is drawn: dark pixels outside the plot area and colour bar.
    let dark_outside = img
        .enumerate_pixels()
        .filter(|(x, y, p)| {
            let (x, y) = (*x as i32, *y as i32);
            let in_plot = geometry.x_px.contains(&x) && geometry.y_px.contains(&y);
            !in_plot && x < geometry.bar_x_px.start && p[0] < 80 && p[1] < 80 && p[2] < 80
        })
        .count();
    assert!(dark_outside > 500, "only {dark_outside} text pixels");
}

#[test]
fn irregular_lattice_cells_are_centred_on_samples() {
    let dir = Scratch::new("irregular");
    let xs = [0.0, 1.0, 4.0];
    let ys = [0.0, 10.0];
    let values = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
    let map = Heatmap::new("irregular", ("x", &xs), ("y", &ys), ("v", &values));
    let path = dir.file("irregular.png");
    let geometry = draw_heatmap_geometry(&path, &map).unwrap();
    assert_eq!(geometry.x_extent, (-0.5, 5.5));
    assert_eq!(geometry.y_extent, (-5.0, 15.0));
    let img = load(&path);
    for (ix, &x) in xs.iter().enumerate() {
        for (iy, &y) in ys.iter().enumerate() {
            let (px, py) = geometry.pixel(x, y);
            let v = values[ix * ys.len() + iy];
            assert_eq!(*img.get_pixel(px, py), viridis(v / 5.0), "cell {ix},{iy}");
        }
    }
    // The edge between x = 1 and x = 4 lies at 2.5: just either side, different cells.
    let (left, py) = geometry.pixel(2.3, 0.0);
    let (right, _) = geometry.pixel(2.7, 0.0);
    assert_eq!(*img.get_pixel(left, py), viridis(2.0 / 5.0));
    assert_eq!(*img.get_pixel(right, py), viridis(4.0 / 5.0));
}

#[test]
fn nan_is_grey_and_fixed_range_is_respected() {
    let dir = Scratch::new("nan");
    let xs = [0.0, 1.0, 2.0];
    let ys = [0.0, 1.0];
    let values = [0.0, 0.25, f64::NAN, 0.5, 0.5, 2.0];
    let map = Heatmap::new("fixed", ("x", &xs), ("y", &ys), ("success", &values)).with_range(0.0, 1.0);
    let path = dir.file("nan.png");
    let geometry = draw_heatmap_geometry(&path, &map).unwrap();
    let img = load(&path);
    let at = |ix: usize, iy: usize| {
        let (px, py) = geometry.pixel(xs[ix], ys[iy]);
        *img.get_pixel(px, py)
    };
    assert_eq!(at(1, 0), NAN_COLOUR);
    assert_eq!(at(0, 1), viridis(0.25));
    // 0.5 is mid-scale under the fixed range, not the top as an automatic range would make it.
    assert_eq!(at(1, 1), viridis(0.5));
    // 2.0 is beyond the range and takes the bright end.
    assert_eq!(at(2, 1), viridis(1.0));
    // The "no data" swatch appears below the colour bar.
    let swatch = img
        .enumerate_pixels()
        .filter(|(x, y, p)| {
            *x as i32 >= geometry.bar_x_px.start && *y as i32 > geometry.bar_y_px.end && **p == NAN_COLOUR
        })
        .count();
    assert!(swatch > 100, "no-data swatch has {swatch} pixels");
}

#[test]
fn marks_are_drawn_where_asked() {
    let dir = Scratch::new("marks");
    let (xs, ys, values) = ramp_on_lattice();
    let plain = Heatmap::new("plain", ("x", &xs), ("y", &ys), ("v", &values));
    let marks = [
        Mark {
            x: xs[3],
            y: ys[4],
            label: "optimum",
        },
        Mark {
            x: xs[11],
            y: ys[9],
            label: "second peak",
        },
    ];
    let marked = plain.with_marks(&marks);
    let plain_path = dir.file("plain.png");
    let marked_path = dir.file("marked.png");
    let geometry = draw_heatmap_geometry(&plain_path, &plain).unwrap();
    assert_eq!(draw_heatmap_geometry(&marked_path, &marked).unwrap(), geometry);
    let (a, b) = (load(&plain_path), load(&marked_path));

    for mark in &marks {
        let (mx, my) = geometry.pixel(mark.x, mark.y);
        // The symbol: white and black strokes (neither occurs in viridis) around the point.
        let window = |img: &RgbImage, colour: Rgb, half: i64| {
            let mut n = 0;
            for dy in -half..=half {
                for dx in -half..=half {
                    let (x, y) = (mx as i64 + dx, my as i64 + dy);
                    if *img.get_pixel(x as u32, y as u32) == colour {
                        n += 1;
                    }
                }
            }
            n
        };
        let white: Rgb = [255, 255, 255];
        let black: Rgb = [0, 0, 0];
        assert_eq!(window(&a, white, 9), 0, "{}: white before marking", mark.label);
        assert!(window(&b, white, 9) > 20, "{}: no white stroke", mark.label);
        assert!(window(&b, black, 9) > 20, "{}: no black stroke", mark.label);
    }
    // The label goes to the left of a mark near the right edge, so it stays in the plot:
    // near-white text pixels (viridis has none) appear left of the second mark and above it.
    let (mx, my) = geometry.pixel(marks[1].x, marks[1].y);
    let label_white = (geometry.x_px.start as u32..mx - 10)
        .flat_map(|x| (my - 30..my - 5).map(move |y| (x, y)))
        .filter(|&(x, y)| b.get_pixel(x, y).iter().all(|&c| c > 200))
        .count();
    assert!(
        label_white > 30,
        "label of the right-edge mark not found ({label_white})"
    );
    // Away from the marks, nothing changed.
    let (fx, fy) = geometry.pixel(xs[8], ys[1]);
    assert_eq!(a.get_pixel(fx, fy), b.get_pixel(fx, fy));
}

#[test]
fn invalid_maps_are_refused_before_any_file_is_written() {
    let dir = Scratch::new("errors");
    let path = dir.file("never.png");
    let xs = [0.0, 1.0, 2.0, 3.0];
    let ys = [0.0, 1.0, 2.0];
    let values = [0.0; 11];
    let map = Heatmap::new("bad", ("x", &xs), ("y", &ys), ("v", &values));
    let err = draw_heatmap(&path, &map).unwrap_err();
    assert!(
        matches!(
            err,
            FigureError::LengthMismatch {
                expected: 12,
                found: 11,
                nx: 4,
                ny: 3
            }
        ),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "11 values for a lattice of 4 x positions by 3 y positions (expected 12)"
    );

    let twelve = [0.0; 12];
    let empty = Heatmap::new("empty", ("x", &[]), ("y", &ys), ("v", &[]));
    assert!(matches!(
        draw_heatmap(&path, &empty),
        Err(FigureError::EmptyAxis { axis: "x" })
    ));
    let empty_y = Heatmap::new("empty", ("x", &xs), ("y", &[]), ("v", &[]));
    assert!(matches!(
        draw_heatmap(&path, &empty_y),
        Err(FigureError::EmptyAxis { axis: "y" })
    ));
    let unsorted = [0.0, 2.0, 1.0, 3.0];
    let map = Heatmap::new("unsorted", ("x", &unsorted), ("y", &ys), ("v", &twelve));
    assert!(matches!(
        draw_heatmap(&path, &map),
        Err(FigureError::NotIncreasing {
            axis: "x",
            index: 2,
            ..
        })
    ));
    let good = Heatmap::new("good", ("x", &xs), ("y", &ys), ("v", &twelve));
    assert!(matches!(
        draw_heatmap(&path, &good.with_range(1.0, 1.0)),
        Err(FigureError::InvalidRange { .. })
    ));
    let outside = [Mark {
        x: 1.0,
        y: 40.0,
        label: "swapped",
    }];
    let err = draw_heatmap(&path, &good.with_marks(&outside)).unwrap_err();
    assert!(matches!(err, FigureError::MarkOutside { .. }), "{err:?}");
    assert!(err.to_string().contains("\"swapped\""), "{err}");
    assert!(!path.exists(), "a refused map left a file behind");

    let err = draw_heatmap(&dir.file("figure.jpg"), &good).unwrap_err();
    assert!(matches!(err, FigureError::NotPng { .. }), "{err:?}");

    let missing = dir.file("no-such-folder").join("figure.png");
    let err = draw_heatmap(&missing, &good).unwrap_err();
    assert!(matches!(err, FigureError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains(&missing.display().to_string()), "{err}");

    assert!(matches!(draw_panels(&path, "none", &[], 2), Err(FigureError::NoPanels)));
    assert!(matches!(
        draw_panels(&path, "zero", &[good], 0),
        Err(FigureError::NoColumns)
    ));
    let err = draw_panels(&path, "one bad", &[good, map], 2).unwrap_err();
    match &err {
        FigureError::Panel { index, source, .. } => {
            assert_eq!(*index, 1);
            assert!(matches!(**source, FigureError::NotIncreasing { .. }));
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().starts_with("panel 1 (\"unsorted\"): "), "{err}");
    assert!(!path.exists());
}

#[test]
fn panels_make_one_png_of_the_announced_size() {
    let dir = Scratch::new("panels");
    let (xs, ys, values) = ramp_on_lattice();
    let flipped: Vec<f64> = values.iter().map(|v| 2.0 - v).collect();
    let titles = [
        "(a) Xpu = 0 m",
        "(b) Xpu = -0.0275 m",
        "(c) Xpu = -0.0475 m",
        "(d) Xpu = -0.06 m",
    ];
    let panels: Vec<Heatmap> = titles
        .iter()
        .enumerate()
        .map(|(i, title)| {
            let v = if i % 2 == 0 { &values } else { &flipped };
            Heatmap::new(title, ("Hpu [m]", &xs), ("Φpu [°]", &ys), ("success", v))
        })
        .collect();
    let path = dir.file("fig8.png");
    let geometries = draw_panels_geometry(&path, "Pick-Up success", &panels, 2).unwrap();
    assert_eq!(panels_size(4, 2), (1280, 480 * 2 + PANELS_TITLE_HEIGHT));
    let img = load(&path);
    assert_eq!(img.dimensions(), panels_size(4, 2));
    assert_eq!(geometries.len(), 4);
    for (i, g) in geometries.iter().enumerate() {
        // Row-major grid: panel i in column i % 2, row i / 2, each FIGURE_SIZE.
        let (col, row) = ((i % 2) as i32, (i / 2) as i32);
        assert!(g.x_px.start >= col * 640 && g.x_px.end <= (col + 1) * 640);
        let top = PANELS_TITLE_HEIGHT as i32 + row * 480;
        assert!(g.y_px.start >= top && g.y_px.end <= top + 480);
        let (hx, hy) = g.pixel(xs[11], ys[12]);
        let want = if i % 2 == 0 { 1.0 } else { 0.0 };
        assert_eq!(*img.get_pixel(hx, hy), viridis(want), "panel {i}");
    }

    // Three panels (Fig. 11) in a row, and in two columns with a gap in the last row.
    let path = dir.file("fig11.png");
    draw_panels(&path, "PiH KDEs", &panels[..3], 3).unwrap();
    assert_eq!(load(&path).dimensions(), (1920, 480 + PANELS_TITLE_HEIGHT));
    draw_panels(&path, "PiH KDEs", &panels[..3], 2).unwrap();
    assert_eq!(load(&path).dimensions(), (1280, 960 + PANELS_TITLE_HEIGHT));
    // More columns than panels does not leave empty columns.
    assert_eq!(panels_size(2, 5), (1280, 480 + PANELS_TITLE_HEIGHT));
}

#[test]
fn single_position_axis_and_constant_map_still_render() {
    let dir = Scratch::new("degenerate");
    let xs = [0.0];
    let ys = [-0.06, -0.0475];
    let values = [0.0, 0.0];
    let map = Heatmap::new("all failed", ("x", &xs), ("y", &ys), ("success", &values));
    let path = dir.file("constant.png");
    let geometry = draw_heatmap_geometry(&path, &map).unwrap();
    let (px, py) = geometry.pixel(0.0, -0.06);
    assert_eq!(*load(&path).get_pixel(px, py), viridis(0.0));
}

#[test]
fn cell_edges_split_neighbours_halfway() {
    assert_eq!(cell_edges(&[0.0, 1.0, 4.0]), vec![-0.5, 0.5, 2.5, 5.5]);
    assert_eq!(cell_edges(&[2.0]), vec![1.0, 3.0]);
    assert_eq!(auto_range(&[f64::NAN, 3.0, -1.0]), (-1.0, 3.0));
    assert_eq!(auto_range(&[0.0, 0.0]), (0.0, 1.0));
    assert_eq!(auto_range(&[f64::NAN]), (0.0, 1.0));
}

#[test]
fn tick_labels_are_short_and_exact() {
    let metres = tick_formatter(0.03);
    assert_eq!(metres(&0.0035), "0.0035");
    assert_eq!(metres(&(0.1 + 0.2 - 0.3 - 0.005)), "-0.005");
    assert_eq!(metres(&-0.0), "0");
    let degrees = tick_formatter(70.0);
    assert_eq!(degrees(&-30.0), "-30");
    assert_eq!(degrees(&2.5), "2.5");
    let newtons = tick_formatter(150.0);
    assert_eq!(newtons(&100.0), "100");
    let density = tick_formatter(3e-6);
    assert_eq!(density(&2.5e-6), "2.50e-6");
    assert_eq!(density(&0.0), "0");
}

#[test]
fn peg_in_hole_like_figure_with_marks_renders() {
    // Figs. 9 and 11: Xpih in metres against Φpih in degrees, a success map, a force map in
    // newtons and their product, the optimum and the second peak marked on the product.
    let dir = Scratch::new("pih");
    let xs: Vec<f64> = (0..13).map(|i| -0.015 + 0.0025 * f64::from(i)).collect();
    let ys: Vec<f64> = (0..15).map(|i| -35.0 + 5.0 * f64::from(i)).collect();
    let bump = |x: f64, y: f64, cx: f64, cy: f64| (-((x - cx) / 0.004).powi(2) - ((y - cy) / 8.0).powi(2)).exp();
    let mut success = Vec::new();
    let mut force = Vec::new();
    let mut product = Vec::new();
    for &x in &xs {
        for &y in &ys {
            let s = (bump(x, y, 0.0035, 5.0) + 0.7 * bump(x, y, -0.01, -30.0)).min(1.0);
            let f = 150.0 * (1.0 - s) * (0.5 + 0.5 * ((x * 300.0).sin()).abs());
            success.push(s);
            force.push(if (x - 0.01).abs() < 1e-9 && y > 20.0 {
                f64::NAN
            } else {
                f
            });
            product.push(s * (1.0 - f / 150.0));
        }
    }
    let marks = [
        Mark {
            x: 0.0035,
            y: 5.0,
            label: "optimum [0.0035 m, 5°]",
        },
        Mark {
            x: -0.01,
            y: -30.0,
            label: "second peak",
        },
    ];
    let panels = [
        Heatmap::new(
            "(a) Success probability map KDE",
            ("Xpih [m]", &xs),
            ("Φpih [°]", &ys),
            ("success rate", &success),
        )
        .with_range(0.0, 1.0),
        Heatmap::new(
            "(b) Force profile map KDE",
            ("Xpih [m]", &xs),
            ("Φpih [°]", &ys),
            ("max contact force [N]", &force),
        )
        .with_range(0.0, 150.0),
        Heatmap::new(
            "(c) Product of the two KDEs",
            ("Xpih [m]", &xs),
            ("Φpih [°]", &ys),
            ("density product", &product),
        )
        .with_marks(&marks),
    ];
    let path = dir.file("fig11.png");
    let start = std::time::Instant::now();
    draw_panels(&path, "Peg-in-Hole after KDE", &panels, 3).unwrap();
    let panels_time = start.elapsed();
    let single = dir.file("fig11c.png");
    let start = std::time::Instant::now();
    draw_heatmap(&single, &panels[2]).unwrap();
    let single_time = start.elapsed();
    eprintln!("render time: 3 panels {panels_time:?}, one heatmap {single_time:?}");
    assert_eq!(load(&path).dimensions(), panels_size(3, 3));
    assert_eq!(load(&single).dimensions(), FIGURE_SIZE);
}
