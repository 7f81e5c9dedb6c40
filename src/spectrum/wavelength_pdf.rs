//! Hero-wavelength sampling guided by the scene's emitters.
//!
//! pbrt-v4's visible-wavelength pdf (Pharr, Jakob & Humphreys 2023, §4.6.5) suits broadband
//! light, but under narrow-band emitters — laser projectors, LEDs, low-pressure lamps — most of
//! its wavelengths carry no light and the image is speckled with colour noise. Here the density is
//! a mixture, ½ · the visible pdf + ½ · the emitters' summed spectra (each weighted by its share of
//! light selection, so by its photometric power) times x̄ + ȳ + z̄, tabulated on 1 nm bins over
//! 360–830 nm (each bin the mean of 4 points in it, so a line narrower than a bin is not missed)
//! and sampled by inverting its piecewise-constant CDF. The visible half keeps every wavelength
//! reachable (reflectance and transmission still vary between lines); the emission half puts
//! samples where the light is. As with pbrt's scheme, the hero's u is rotated by ¼, ½, ¾ for the
//! other three wavelengths, so each is marginally distributed by the same pdf and the film
//! estimator Σ L(λᵢ)/(4 p(λᵢ)) is unchanged.

use super::sampled::{
    rotated_u, visible_wavelength_pdf, SampledWavelengths, LAMBDA_MAX_NM, LAMBDA_MIN_NM, N_SAMPLES,
};

/// Number of 1 nm bins over 360–830 nm.
const BINS: usize = (LAMBDA_MAX_NM - LAMBDA_MIN_NM) as usize;

/// Cells of the guide table that starts each CDF inversion near its answer (a power of two, so
/// that u · cells is exact in f32).
const GUIDE_CELLS: usize = 1024;

/// Entries of 1.0 after the CDF's last, so that the scan of [`WavelengthPdf::sample_wavelengths`]
/// can compare eight entries from any bin.
const CDF_PAD: usize = 7;

/// A piecewise-constant wavelength pdf over 360–830 nm.
#[derive(Clone, Debug)]
pub struct WavelengthPdf {
    /// Density of each 1 nm bin, per nm (sums to 1).
    density: Vec<f32>,
    /// CDF at the bins' upper edges; `cdf[BINS − 1]` = 1, followed by [`CDF_PAD`] more 1s.
    cdf: Vec<f32>,
    /// For each cell k of [0, 1), the number of CDF values ≤ k / `GUIDE_CELLS`: where the
    /// inversion of any u in the cell starts its scan (Chen & Asau's guide table, 1974).
    guide: Vec<u16>,
}

impl WavelengthPdf {
    /// The mixture ½ visible + ½ `emission`·(x̄ + ȳ + z̄): `emission(λ)` is the scene's summed,
    /// power-weighted emitter spectrum and `sensitivity(λ)` is x̄ + ȳ + z̄. Without emission (zero
    /// everywhere), the visible pdf alone.
    #[must_use]
    pub fn guided(emission: impl Fn(f32) -> f32, sensitivity: impl Fn(f32) -> f32) -> Self {
        let bin_mean = |f: &dyn Fn(f32) -> f32, b: usize| {
            (0..4)
                .map(|k| f(LAMBDA_MIN_NM + b as f32 + (k as f32 + 0.5) / 4.0))
                .sum::<f32>()
                / 4.0
        };
        let guide: Vec<f64> = (0..BINS)
            .map(|b| {
                let g = bin_mean(&|l| emission(l).max(0.0) * sensitivity(l).max(0.0), b);
                if g.is_finite() {
                    f64::from(g)
                } else {
                    0.0
                }
            })
            .collect();
        let guide_total: f64 = guide.iter().sum();
        let visible: Vec<f64> = (0..BINS)
            .map(|b| f64::from(bin_mean(&visible_wavelength_pdf, b)))
            .collect();
        let visible_total: f64 = visible.iter().sum();
        let density: Vec<f64> = if guide_total > 0.0 {
            (0..BINS)
                .map(|b| 0.5 * visible[b] / visible_total + 0.5 * guide[b] / guide_total)
                .collect()
        } else {
            visible.iter().map(|v| v / visible_total).collect()
        };
        Self::from_bin_probabilities(&density)
    }

    /// The visible pdf alone, tabulated.
    #[must_use]
    pub fn visible() -> Self {
        Self::guided(|_| 0.0, |_| 0.0)
    }

    fn from_bin_probabilities(p: &[f64]) -> Self {
        let total: f64 = p.iter().sum();
        let mut acc = 0.0;
        let mut cdf = Vec::with_capacity(BINS);
        for v in p {
            acc += v / total;
            cdf.push(acc as f32);
        }
        *cdf.last_mut().expect("bins") = 1.0;
        cdf.extend([1.0; CDF_PAD]);
        let guide = (0..GUIDE_CELLS)
            .map(|k| {
                let cell_start = k as f32 / GUIDE_CELLS as f32;
                cdf[..BINS].partition_point(|&c| c <= cell_start) as u16
            })
            .collect();
        Self {
            // 1 nm bins: probability = density per nm.
            density: p.iter().map(|v| (v / total) as f32).collect(),
            cdf,
            guide,
        }
    }

    /// Density at `lambda_nm`, per nm (0 outside 360–830 nm).
    #[must_use]
    pub fn pdf(&self, lambda_nm: f32) -> f32 {
        if !(LAMBDA_MIN_NM..LAMBDA_MAX_NM).contains(&lambda_nm) {
            return 0.0;
        }
        self.density[((lambda_nm - LAMBDA_MIN_NM) as usize).min(BINS - 1)]
    }

    /// Inverse CDF: a wavelength (nm) and its density for u ∈ [0, 1).
    #[inline]
    #[must_use]
    pub fn sample(&self, u: f32) -> (f32, f32) {
        self.in_bin(self.cdf[..BINS].partition_point(|&c| c <= u), u)
    }

    /// The wavelength and density for u in bin `b` (the first bin whose upper CDF exceeds u).
    #[inline(always)]
    fn in_bin(&self, b: usize, u: f32) -> (f32, f32) {
        let b = b.min(BINS - 1);
        let lo = if b == 0 { 0.0 } else { self.cdf[b - 1] };
        let p = self.cdf[b] - lo;
        // Kept 1e-3 nm inside the bin: near 830 nm an f32 step is 6e-5 nm, and a wavelength
        // rounded onto the next bin's edge would not have this bin's density.
        let within = if p > 0.0 {
            ((u - lo) / p).clamp(0.0, 0.999)
        } else {
            0.5
        };
        (LAMBDA_MIN_NM + b as f32 + within, self.density[b])
    }

    /// The four wavelengths of a path: the hero from u, the others from u + i/4 (mod 1).
    ///
    /// Each inversion starts at its cell of the guide table and scans up to the first bin whose
    /// CDF exceeds u: the bin [`Self::sample`]'s `partition_point` finds, where a binary search
    /// takes nine dependent steps. The scan compares eight CDF entries at once and counts those
    /// ≤ u (a run from the start, the CDF being monotone). With the visible half in the mixture
    /// a guide cell spans at most seven bins, so one comparison settles every scan. A scan one
    /// bin at a time took 40 ns for the four wavelengths (`examples/wavelength_sampling.rs`),
    /// most of it mispredicted loop exits, as there are more cells than bins and the step count
    /// is 0 or 1 at random; this one takes 15 ns.
    #[inline]
    #[must_use]
    pub fn sample_wavelengths(&self, u: f32) -> SampledWavelengths {
        let us = rotated_u(u);
        let cdf: &[f32; BINS + CDF_PAD] = self.cdf.as_slice().try_into().expect("padded CDF");
        let guide: &[u16; GUIDE_CELLS] = self.guide.as_slice().try_into().expect("guide cells");
        // A u of 1 or more (no sampler gives one) is taken as the largest float below 1, which
        // every u < 1 already is at most: the scan must stop inside the padding.
        let us = us.map(|u| u.min(1.0 - f32::EPSILON / 2.0));
        let bins = us.map(|u| {
            // Exact: `GUIDE_CELLS` is a power of two, so the cell's start is ≤ u.
            let cell = ((u * GUIDE_CELLS as f32) as usize).min(GUIDE_CELLS - 1);
            first_above(cdf, usize::from(guide[cell]), u)
        });
        let mut lambda = [0.0; N_SAMPLES];
        let mut pdf = [0.0; N_SAMPLES];
        for i in 0..N_SAMPLES {
            (lambda[i], pdf[i]) = self.in_bin(bins[i], us[i]);
        }
        SampledWavelengths {
            lambda_nm: glam::Vec4::from_array(lambda),
            pdf: glam::Vec4::from_array(pdf),
        }
    }
}

/// The first bin from `start` on whose CDF exceeds u < 1 (so `start` ≤ that bin ≤ `BINS` − 1:
/// the last entry and the padding are 1), eight entries at a time.
#[inline(always)]
fn first_above(cdf: &[f32; BINS + CDF_PAD], start: usize, u: f32) -> usize {
    debug_assert!(u < 1.0 || u.is_nan());
    let mut b = start;
    loop {
        let chunk: &[f32; 8] = cdf[b..b + 8].try_into().expect("eight entries");
        // A count without a branch per entry: the entries ≤ u are a run from the start.
        let at_most_u: usize = chunk.iter().map(|&c| usize::from(c <= u)).sum();
        b += at_most_u;
        if at_most_u < 8 {
            return b;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::N_SAMPLES;

    /// A 2 nm-wide line at 532 nm on a dim broadband floor.
    fn laser(l: f32) -> f32 {
        if (531.0..533.0).contains(&l) {
            100.0
        } else {
            0.01
        }
    }

    #[test]
    fn density_integrates_to_one_and_matches_its_samples() {
        let d = WavelengthPdf::guided(laser, |_| 1.0);
        let integral: f64 = (0..BINS)
            .map(|b| f64::from(d.pdf(LAMBDA_MIN_NM + b as f32 + 0.5)))
            .sum();
        assert!((integral - 1.0).abs() < 1e-5, "{integral}");
        // Histogram of stratified samples against the density, per bin.
        let n = 470_000;
        let mut counts = vec![0u32; BINS];
        for i in 0..n {
            let (l, p) = d.sample((i as f32 + 0.5) / n as f32);
            assert!((LAMBDA_MIN_NM..LAMBDA_MAX_NM).contains(&l));
            assert_eq!(p, d.pdf(l));
            counts[(l - LAMBDA_MIN_NM) as usize] += 1;
        }
        for (b, &count) in counts.iter().enumerate() {
            let expected = f64::from(d.pdf(LAMBDA_MIN_NM + b as f32 + 0.5)) * n as f64;
            assert!(
                (f64::from(count) - expected).abs() <= 2.0 + 1e-3 * expected,
                "bin {b}: {count} vs {expected}"
            );
        }
        // Half of the samples fall on the line (the emission half of the mixture).
        let on_line: u32 = counts[171..173].iter().sum();
        assert!(on_line as f64 > 0.49 * n as f64, "{on_line}");
    }

    /// The guided scan of `sample_wavelengths` lands in the same bins as `partition_point` in
    /// `sample`, bit for bit, including u exactly on a CDF value or a guide cell's edge, and at 0.
    #[test]
    fn four_lane_search_matches_partition_point() {
        for d in [
            WavelengthPdf::guided(laser, |_| 1.0),
            WavelengthPdf::visible(),
        ] {
            check_against_partition_point(&d);
        }
    }

    #[test]
    fn scan_continues_past_eight_bins() {
        // The mixtures `guided` builds keep the visible half, so a guide cell spans at most
        // seven bins and one comparison of eight entries settles every scan. A density with
        // nearly empty bins around a spike needs more: the scan must go on past the first eight.
        let mut p = vec![1e-9; BINS];
        p[100] = 1.0;
        p[300] = 1.0;
        let d = WavelengthPdf::from_bin_probabilities(&p);
        let widest = d
            .guide
            .windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .expect("cells");
        assert!(widest > 8, "widest guide cell spans {widest} bins");
        check_against_partition_point(&d);
        let laser = WavelengthPdf::guided(laser, |_| 1.0);
        let widest = laser.guide.windows(2).map(|w| w[1] - w[0]).max();
        assert!(widest < Some(8), "{widest:?}");
    }

    #[test]
    fn u_at_or_above_one_gets_the_last_bins() {
        let mut p = vec![1e-9; BINS];
        p[10] = 1.0;
        let d = WavelengthPdf::from_bin_probabilities(&p);
        // The binary search of `sample` at the largest float below 1 (the first bin whose f32 CDF
        // rounds to 1).
        let below_one = d.sample(1.0 - f32::EPSILON / 2.0);
        for u in [1.0, 1.5, 7.0, f32::INFINITY] {
            let wl = d.sample_wavelengths(u);
            // The lanes that do not wrap below 1 are those of the largest u below 1.
            for i in 0..N_SAMPLES {
                let rotated = rotated_u(u)[i];
                if rotated >= 1.0 {
                    assert_eq!((wl.lambda_nm[i], wl.pdf[i]), below_one, "u {u} lane {i}");
                }
                assert!((LAMBDA_MIN_NM..LAMBDA_MAX_NM).contains(&wl.lambda_nm[i]));
            }
        }
    }

    fn check_against_partition_point(d: &WavelengthPdf) {
        let mut us: Vec<f32> = (0..20_000).map(|i| i as f32 / 20_000.0).collect();
        us.extend(d.cdf.iter().copied().filter(|&c| c < 1.0));
        us.extend(d.cdf.iter().map(|&c| f32::from_bits(c.to_bits() - 1)));
        us.extend((0..GUIDE_CELLS).map(|k| k as f32 / GUIDE_CELLS as f32));
        us.extend(
            (1..GUIDE_CELLS).map(|k| f32::from_bits((k as f32 / GUIDE_CELLS as f32).to_bits() - 1)),
        );
        for &u in &us {
            let wl = d.sample_wavelengths(u);
            for i in 0..N_SAMPLES {
                let mut ui = u + i as f32 / N_SAMPLES as f32;
                if ui >= 1.0 {
                    ui -= 1.0;
                }
                let (l, p) = d.sample(ui);
                assert_eq!((wl.lambda_nm[i], wl.pdf[i]), (l, p), "u {u} lane {i}");
            }
        }
    }

    #[test]
    fn without_emission_it_is_the_visible_pdf() {
        let d = WavelengthPdf::visible();
        for l in [380.0f32, 450.5, 538.0, 700.25, 829.0] {
            let bin = l.floor();
            let mean = (0..4)
                .map(|k| visible_wavelength_pdf(bin + (k as f32 + 0.5) / 4.0))
                .sum::<f32>()
                / 4.0;
            assert!((d.pdf(l) / mean - 1.0).abs() < 1e-3, "{l}");
        }
    }

    #[test]
    fn estimator_of_a_line_integral_is_exact_in_expectation() {
        // ∫ laser(λ) dλ estimated with the guided pdf's rotated samples: mean of Σ f/(4p).
        let d = WavelengthPdf::guided(laser, |_| 1.0);
        let exact: f64 = 2.0 * 100.0 + 468.0 * 0.01;
        let n = 4096;
        let mut sum = 0.0f64;
        for i in 0..n {
            let wl = d.sample_wavelengths((i as f32 + 0.5) / n as f32);
            for k in 0..N_SAMPLES {
                sum += f64::from(laser(wl.lambda_nm[k]) / wl.pdf[k]) / N_SAMPLES as f64;
            }
        }
        let estimate = sum / n as f64;
        assert!(
            (estimate / exact - 1.0).abs() < 1e-3,
            "{estimate} vs {exact}"
        );
    }
}
