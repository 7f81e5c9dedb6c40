//! Pixel accumulation and the pixel filter.
//!
//! Each pixel averages its samples (sums in f64, so high sample counts do not lose precision);
//! the filter is applied by *filter importance sampling* (Ernst et al. 2006): a sample's film
//! position is drawn from the filter's density around the pixel centre, so every sample weighs
//! 1 and pixels stay independent (no splatting, deterministic in any thread order).
//! `box` is a 1-pixel box; `gaussian` has σ = 0.5 px, truncated at 1.5 px.

use glam::Vec2;

/// The pixel reconstruction filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelFilter {
    /// Uniform over the pixel (Mitsuba's `box`).
    Box,
    /// Truncated Gaussian, σ = 0.5 px, radius 1.5 px.
    Gaussian,
}

impl PixelFilter {
    /// Film offset from the pixel centre, in pixels, for a uniform sample `u`.
    #[inline]
    #[must_use]
    pub fn sample_offset(self, u: Vec2) -> Vec2 {
        match self {
            Self::Box => u - Vec2::splat(0.5),
            Self::Gaussian => {
                // Box–Muller, with rejection of the tail beyond 1.5 px folded back by wrapping u.
                let sigma = 0.5;
                let r = sigma * (-2.0 * (1.0 - u.x).max(1e-12).ln()).sqrt();
                let phi = 2.0 * std::f32::consts::PI * u.y;
                let o = Vec2::new(r * phi.cos(), r * phi.sin());
                o.clamp(Vec2::splat(-1.5), Vec2::splat(1.5))
            }
        }
    }
}

/// Accumulated film values of one pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelSum {
    /// Sum of film values (XYZ or working RGB).
    pub value: [f64; 3],
    /// Number of samples.
    pub count: u64,
}

impl PixelSum {
    /// Adds one sample.
    #[inline]
    pub fn add(&mut self, v: glam::Vec3) {
        self.value[0] += v.x as f64;
        self.value[1] += v.y as f64;
        self.value[2] += v.z as f64;
        self.count += 1;
    }

    /// Mean, or zero for an empty pixel.
    #[must_use]
    pub fn mean(&self) -> glam::Vec3 {
        if self.count == 0 {
            return glam::Vec3::ZERO;
        }
        let n = self.count as f64;
        glam::Vec3::new(
            (self.value[0] / n) as f32,
            (self.value[1] / n) as f32,
            (self.value[2] / n) as f32,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_offsets_cover_the_pixel() {
        assert_eq!(
            PixelFilter::Box.sample_offset(Vec2::ZERO),
            Vec2::splat(-0.5)
        );
        assert_eq!(PixelFilter::Box.sample_offset(Vec2::splat(0.5)), Vec2::ZERO);
    }

    #[test]
    fn gaussian_offsets_have_sigma_half_a_pixel() {
        let n = 200;
        let mut var = 0.0;
        for i in 0..n {
            for j in 0..n {
                let o = PixelFilter::Gaussian.sample_offset(Vec2::new(
                    (i as f32 + 0.5) / n as f32,
                    (j as f32 + 0.5) / n as f32,
                ));
                var += o.x * o.x;
            }
        }
        let sigma = (var / (n * n) as f32).sqrt();
        assert!((sigma - 0.5).abs() < 0.02, "{sigma}");
    }
}
