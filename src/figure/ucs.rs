//! `ucs-gamuts` (Figs. 8.9 and 8.12): the CIE 1976 UCS u′v′ diagram with the gamuts of sRGB,
//! DCI-P3, ACEScg and Rec.2020 and their white points.
//!
//! u′ = 4x / (−2x + 12y + 3), v′ = 9y / (−2x + 12y + 3) (CIE 015:2018 §8.1, eq. 8.11–8.12), from
//! [`crate::color::xyz::xy_to_uv_prime`]; primaries and whites from [`RgbSpace`] (IEC 61966-2-1,
//! SMPTE RP 431-2, ACES S-2014-004, ITU-R BT.2020). The inside of the locus is filled as in
//! `chromaticity` (each u′v′ mapped back to xy). In u′v′ equal distances are closer to equal
//! perceived differences than in xy, so gamut areas compare more fairly.

use glam::DVec2;

use super::chromaticity::{diagram_base, LABELLED_NM};
use super::draw::{Curve, Drawing, LegendAt, Marker};
use crate::color::spectral_locus;
use crate::color::xyz::{uv_prime_to_xy, xy_to_uv_prime, xyz_to_uv_prime};
use crate::color::{Observer, RgbSpace};

/// One gamut in u′v′.
#[derive(Debug, Clone, PartialEq)]
pub struct Gamut {
    /// Display name, e.g. `"sRGB"`.
    pub name: String,
    /// The library's space name, e.g. `"srgb"`.
    pub space: String,
    /// u′v′ of R, G, B.
    pub primaries_uv: [DVec2; 3],
    /// u′v′ of the white.
    pub white_uv: DVec2,
    /// Area of the triangle in u′v′.
    pub area: f64,
}

/// The u′v′ diagram's series.
#[derive(Debug, Clone, PartialEq)]
pub struct UcsData {
    /// Observer name.
    pub observer: String,
    /// The spectral locus, (λ nm, u′v′).
    pub locus: Vec<(f64, DVec2)>,
    /// Labelled locus points, (λ nm, u′v′).
    pub labelled: Vec<(f64, DVec2)>,
    /// sRGB, DCI-P3, ACEScg, Rec.2020.
    pub gamuts: Vec<Gamut>,
}

impl UcsData {
    /// The gamut called `name` (display name).
    #[must_use]
    pub fn gamut(&self, name: &str) -> Option<&Gamut> {
        self.gamuts.iter().find(|g| g.name == name)
    }
}

fn triangle_area(p: [DVec2; 3]) -> f64 {
    0.5 * ((p[1] - p[0]).perp_dot(p[2] - p[0])).abs()
}

/// The u′v′ data for `observer`'s locus.
#[must_use]
pub fn data(observer: &Observer) -> UcsData {
    let locus = spectral_locus(observer)
        .into_iter()
        .map(|(l, xy)| (l, xy_to_uv_prime(xy)))
        .collect();
    let labelled = LABELLED_NM
        .iter()
        .map(|&l| (l, xyz_to_uv_prime(observer.xyz_bar(l))))
        .collect();
    let gamuts = [
        ("sRGB", RgbSpace::srgb()),
        ("DCI-P3", RgbSpace::dci_p3()),
        ("ACEScg", RgbSpace::acescg()),
        ("Rec.2020", RgbSpace::rec2020()),
    ]
    .into_iter()
    .map(|(name, s)| {
        let primaries_uv = s.primaries_xy.map(xy_to_uv_prime);
        Gamut {
            name: name.to_owned(),
            space: s.name.clone(),
            primaries_uv,
            white_uv: xy_to_uv_prime(s.white_xy),
            area: triangle_area(primaries_uv),
        }
    })
    .collect();
    UcsData {
        observer: observer.name().to_owned(),
        locus,
        labelled,
        gamuts,
    }
}

fn uv_to_xy(p: (f64, f64)) -> DVec2 {
    uv_prime_to_xy(DVec2::new(p.0, p.1))
}

const GAMUT_COLOURS: [[u8; 3]; 4] = [[0, 0, 0], [200, 30, 30], [30, 60, 200], [90, 90, 90]];

/// The `ucs-gamuts` plot.
#[must_use]
pub fn drawing(d: &UcsData) -> Drawing {
    let d65 = xy_to_uv_prime(RgbSpace::srgb().white_xy);
    let mut plot = diagram_base(
        format!(
            "CIE 1976 u′v′ diagram with RGB gamuts ({}; locus in nm)",
            d.observer
        ),
        ("u′", "v′"),
        ((0.0, 0.65), (0.0, 0.65)),
        &d.locus,
        &d.labelled,
        d65,
        uv_to_xy,
    );
    for (g, color) in d.gamuts.iter().zip(GAMUT_COLOURS) {
        let p = g.primaries_uv.map(|v| (v.x, v.y));
        let c = Curve::new(
            format!("{} (u′v′ area {:.4})", g.name, g.area),
            vec![p[0], p[1], p[2], p[0]],
            color,
        );
        plot.curves
            .push(if g.name == "Rec.2020" { c.dashed() } else { c });
    }
    // Whites: several spaces share D65; one marker per distinct white.
    let mut whites: Vec<(DVec2, Vec<&str>)> = Vec::new();
    for g in &d.gamuts {
        match whites
            .iter_mut()
            .find(|(w, _)| w.distance(g.white_uv) < 1e-9)
        {
            Some((_, names)) => names.push(&g.name),
            None => whites.push((g.white_uv, vec![&g.name])),
        }
    }
    for (w, names) in &whites {
        let (which, offset_px) = if w.distance(d65) < 1e-9 {
            ("D65", (12, 14))
        } else if names.contains(&"DCI-P3") {
            ("DCI white", (-170, -18))
        } else {
            ("ACES white", (12, -12))
        };
        plot.markers.push(Marker {
            at: (w.x, w.y),
            label: format!("{which} ({})", names.join(", ")),
            color: [255, 255, 255],
            offset_px,
        });
    }
    plot.legend = LegendAt::LowerRight;
    Drawing::Plot(plot)
}
