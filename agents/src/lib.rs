//! bottlegym-agents
