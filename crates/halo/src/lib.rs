//! # wlmap-halo
//!
//! Dark-matter haloes for wlmap's cluster simulations: the Weinberg & Kamionkowski (2003)
//! virial overdensity, the concentration–mass relation, and the lensing functions of the
//! Takada & Jain (2003) truncated NFW profile (surface density Σ, mean Σ̄(<R), excess ΔΣ), in
//! physical h-units (`docs/methods/simulation.md` §3–§5). Untruncated NFW functions (Wright &
//! Brainerd 2000) are included as references.
//!
//! ```
//! use wlmap_core::Cosmology;
//! use wlmap_cosmo::Distances;
//! use wlmap_halo::{Concentration, Overdensity, TruncatedNfw};
//!
//! let dist = Distances::new(&Cosmology::paper()).unwrap();
//! let halo = TruncatedNfw::new(&dist, 2e14, 0.35, &Concentration::Fixed(4.0), Overdensity::Wk03Mean)
//!     .unwrap();
//! assert!((halo.r_vir / 1.00959230 - 1.0).abs() < 1e-8);
//! // Tangential shear of a source at z = 1, 0.5 h⁻¹ Mpc from the centre:
//! let gamma_t = halo.delta_sigma(0.5) * dist.sigma_crit_inv(halo.z, 1.0);
//! assert!((gamma_t / 2.7180071e-2 - 1.0).abs() < 1e-7);
//! ```

mod concentration;
mod nfw_untruncated;
mod nonlinear_mass;
mod overdensity;
mod tj03;
mod truncated_nfw;

pub use concentration::{Concentration, ConcentrationModel, M_STAR_PAPER};
pub use nfw_untruncated::{nfw_untruncated_f, nfw_untruncated_g, nfw_untruncated_h};
pub use nonlinear_mass::{mass_to_radius, LinearPower, LinearPowerParams};
pub use overdensity::{delta_c_bn98, delta_collapse, delta_vir_wk03, Overdensity};
pub use tj03::{
    nfw_m, tj03_f, tj03_f_at_1, tj03_f_integral, tj03_f_slope_at_1, tj03_g, tj03_g_closed_form,
    tj03_h,
};
pub use truncated_nfw::TruncatedNfw;
