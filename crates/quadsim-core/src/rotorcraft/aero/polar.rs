//! The section polar beyond stall: the paper's clipping, or the Viterna-Corrigan extension to
//! ±180° (docs/physics.md §3).

use serde::{Deserialize, Serialize};

/// The lift and drag coefficients beyond the stall angle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PostStall {
    /// C_L held at its stall value (with the sign of α), C_D = c_d + k C_L² held with it: the
    /// default, continuous, and never reached in the paper's cases.
    #[default]
    Clip,
    /// Viterna & Corrigan (1982) from the stall angle to 90°, mirrored to ±180° so that
    /// reverse flow (U_T < 0) is continuous: C_D rises to C_D,max = 1.11 + 0.018 AR at 90°
    /// (AR = l_b / c), C_L falls to 0 there ([`Viterna`]).
    Viterna,
}

impl PostStall {
    pub(super) fn is_clip(&self) -> bool {
        *self == PostStall::Clip
    }
}

/// The Viterna-Corrigan post-stall extension (Viterna & Corrigan, "Fixed pitch rotor performance
/// of large horizontal axis wind turbines", NASA CP-2230, 1982) of the linear polar
/// `C_L = C_L0 + C_Lα α`, `C_D = c_d + k C_L²` beyond the stall angle α_s, for α in radians
/// (wrapped to (−π, π]). For α_s ≤ α ≤ π/2:
///
/// ```text
/// C_L = A₁ sin 2α + A₂ cos²α / sin α,   C_D = B₁ sin²α + B₂ cos α,
/// B₁ = C_D,max, A₁ = B₁ / 2, A₂ = (C_Ls − C_D,max sin α_s cos α_s) sin α_s / cos²α_s,
/// B₂ = (C_Ds − C_D,max sin²α_s) / cos α_s,
/// ```
///
/// (C_Ls, C_Ds the linear polar at α_s, so both are continuous there); for π/2 < α ≤ π the
/// mirror `C_L(α) = −C_L(π − α)`, `C_D(α) = C_D(π − α)` (the linear polar again within α_s of
/// π: the flow from the trailing edge); negative α is the same construction for the polar with
/// C_L0 → −C_L0, so C_L and C_D are continuous over the whole circle.
///
/// A₂ and B₂ of both sides are made once, in [`Viterna::new`]: made at each section point, the
/// stall angle's sine and cosine were hoisted by the compiler out of the loads' loops and paid
/// at every evaluation, whichever polar was chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viterna {
    cla: f64,
    cd0: f64,
    k: f64,
    stall: f64,
    cd_max: f64,
    /// C_L0, A₂ and B₂ of the side α ≥ 0 (index 0) and of the mirrored side α < 0, whose polar
    /// has C_L0 → −C_L0 (index 1).
    sides: [(f64, f64, f64); 2],
}

impl Viterna {
    /// The extension of the polar `C_L = cl0 + cla α`, `C_D = cd0 + k C_L²` beyond `stall`
    /// (rad), with C_D,max = `cd_max`.
    pub fn new(cl0: f64, cla: f64, cd0: f64, k: f64, stall: f64, cd_max: f64) -> Self {
        let (ss, cs) = stall.sin_cos();
        let side = |c0: f64| {
            let cls = c0 + cla * stall;
            let cds = cd0 + k * cls * cls;
            let a2 = (cls - cd_max * ss * cs) * ss / (cs * cs);
            let b2 = (cds - cd_max * ss * ss) / cs;
            (c0, a2, b2)
        };
        Self {
            cla,
            cd0,
            k,
            stall,
            cd_max,
            sides: [side(cl0), side(-cl0)],
        }
    }

    /// (C_L, C_D) at `alpha` (rad, any value).
    pub fn coefficients(&self, alpha: f64) -> (f64, f64) {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        let a = alpha - TAU * ((alpha + PI) / TAU).floor();
        let a = if a == -PI { PI } else { a };
        // One side, at |α| = `x` in [0, π].
        let side = |(c0, a2, b2): (f64, f64, f64), x: f64| -> (f64, f64) {
            let upto_90 = |y: f64| -> (f64, f64) {
                if y <= self.stall {
                    let cl = c0 + self.cla * y;
                    return (cl, self.cd0 + self.k * cl * cl);
                }
                let (sy, cy) = y.sin_cos();
                (
                    0.5 * self.cd_max * (2.0 * y).sin() + a2 * cy * cy / sy,
                    self.cd_max * sy * sy + b2 * cy,
                )
            };
            if x <= FRAC_PI_2 {
                upto_90(x)
            } else {
                let (cl, cd) = upto_90(PI - x);
                (-cl, cd)
            }
        };
        if a >= 0.0 {
            side(self.sides[0], a)
        } else {
            let (cl, cd) = side(self.sides[1], -a);
            (-cl, cd)
        }
    }
}
