//! Scene-to-screen transform: exposure, tone reproduction, gamut mapping, 3D LUT grading and
//! display encoding (SDR sRGB/BT.1886/gamma 2.2, HDR10 PQ, HLG, scRGB).
//!
//! Transfer functions follow IEC 61966-2-1, ITU-R BT.709 / BT.1886 / BT.2100 and SMPTE ST 2084;
//! see [`transfer`].

pub mod transfer;
