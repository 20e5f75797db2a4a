//! # wlmap-fourier
//!
//! Fourier-space building blocks of the 2D mass-mapping methods
//! (`docs/methods/reconstruction-2d.md` §0, §2, §3): a reusable 2D complex FFT plan ([`Fft2`]),
//! Kaiser–Squires inversion with explicit Nyquist and padding policies ([`KaiserSquires`]), the
//! reduced-shear iteration, separable Gaussian smoothing ([`GaussianSmoother`]) with its noise
//! factor and scale conversions, and isotropic power spectra.
//!
//! Conventions: maps are `[y][x]`; forward FFT unnormalised, inverse with `1/N_pix`;
//! frequencies in cycles per pixel in numpy `fftfreq` order, k1 along x (axis 1), k2 along y
//! (axis 0); shear γ1 = −γ_t cos 2φ, γ2 = −γ_t sin 2φ; `κ̂ = D* γ̂` with
//! `D = (k1 + i k2)²/|k|²`, and `κ̂_B = P1 γ̂2 − P2 γ̂1`.
//!
//! Plan once, run many: plans are `Send + Sync` and immutable; each thread keeps a workspace
//! (`KsWorkspace`, `SmoothingWorkspace`, `Fft2Workspace`), and the `*_into` / `*_complex`
//! methods then do not allocate. Plain-named methods allocate their outputs for convenience.
//! Constructors take the array shape **y first**: `new(ny, nx, …)`.
//!
//! ```
//! use wlmap_fourier::{GaussianSmoother, KaiserSquires, NyquistPolicy, SmoothBorder};
//! use ndarray::Array2;
//! let (ny, nx) = (64, 64);
//! let ks = KaiserSquires::new(ny, nx, NyquistPolicy::Complex).unwrap();
//! let g1 = Array2::from_shape_fn((ny, nx), |(y, x)| ((x + 2 * y) % 5) as f64 * 0.01);
//! let g2 = Array2::<f64>::zeros((ny, nx));
//! let mut ws = ks.workspace();
//! let (mut ke, mut kb) = (Array2::zeros((ny, nx)), Array2::zeros((ny, nx)));
//! ks.shear_to_kappa_into(g1.view(), g2.view(), ke.view_mut(), kb.view_mut(), &mut ws).unwrap();
//! assert!(ke.mean().unwrap().abs() < 1e-15); // mass-sheet degeneracy: zero mean
//! let smooth = GaussianSmoother::new(ny, nx, 2.0, SmoothBorder::Periodic).unwrap();
//! let map = smooth.apply(ke.view()).unwrap();
//! assert!((smooth.noise_factor() - 0.1410524).abs() < 1e-7); // σ_noise multiplier
//! # let _ = map;
//! ```

mod fft2;
mod frequencies;
mod gaussian_smoothing;
mod kaiser_squires;
mod power_spectrum;
mod reduced_shear;
mod smoothing_scale;

pub use fft2::{Fft2, Fft2Workspace};
pub use frequencies::{fftfreq, frequency_magnitude, signed_index};
pub use gaussian_smoothing::{
    gaussian_kernel_1d, kernel_radius, GaussianSmoother, SmoothBorder, SmoothingWorkspace,
};
pub use kaiser_squires::{KaiserSquires, KsParams, KsWorkspace, NyquistPolicy, PadPlacement};
pub use num_complex::Complex64;
pub use power_spectrum::{
    isotropic_power_spectrum, isotropic_power_spectrum_with, IsotropicBinning,
};
pub use reduced_shear::{reduced_shear_to_kappa, ReducedShear, ReducedShearOutcome};
pub use smoothing_scale::{
    arcmin_to_pixels, fwhm_from_sigma, pixels_to_arcmin, sigma_from_fwhm, sigma_from_theta_g,
    theta_g_from_sigma, FWHM_PER_SIGMA,
};
