//! Tristimulus domain (placeholder).
