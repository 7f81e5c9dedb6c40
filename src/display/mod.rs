//! Scene-to-screen transform (placeholder).
