//! Support-constrained iterative reconstruction from the filtered coefficients (spec
//! `docs/methods/reconstruction-2d.md` §5.6).

use crate::params::{ResidualUpdate, Synthesis};
use crate::plan::{MrLensPlan, Scratch};
use ndarray::{ArrayView3, ArrayViewMut2, Axis, Zip};
use wlmap_core::Result;
use wlmap_starlet::StarletWorkspace;

impl MrLensPlan {
    /// The synthesis `R` of the preset (`docs/methods/reconstruction-2d.md` §1.4): gen-1 `Sum` or
    /// the gen-2 recursion `Gen2`.
    fn synthesise(
        &self,
        coeffs: ArrayView3<f64>,
        out: ArrayViewMut2<f64>,
        ws: &mut StarletWorkspace,
    ) -> Result<()> {
        match self.switches.synthesis {
            Synthesis::Sum => self.starlet.synthesis_sum_into(coeffs, out),
            Synthesis::Gen2 => self.starlet.synthesis_gen2_into(coeffs, out, ws),
        }
    }

    /// `docs/methods/reconstruction-2d.md` §5.6, on `W̃ = sc.wf` (coarse plane zeroed first if
    /// `drop_coarse`) and the support `M = sc.support`; leaves the image in `sc.image`:
    ///
    /// ```text
    /// I₀ = R(W̃)
    /// repeat n_iter times:
    ///     E_b = M_b ⊙ (W̃_b − T(I)_b)   wavelet bands b ≥ first_detect_scale (0 below)
    ///     E_J = W̃_J − T(I)_J            coarse plane, unrestricted
    ///     Δ = R(E);  I ← I + max(Δ, 0) (PositiveOnly)  or  I ← I + Δ (Full)
    /// if positivity: I ← max(I, 0)
    /// ```
    pub(crate) fn support_constrained_reconstruction(&self, sc: &mut Scratch) -> Result<()> {
        let p = &self.params;
        let j_planes = p.scales - 1;
        let fds = p.first_detect_scale;
        if p.drop_coarse {
            sc.wf.index_axis_mut(Axis(0), j_planes).fill(0.0);
        }
        self.synthesise(sc.wf.view(), sc.image.view_mut(), &mut sc.ws)?;
        for _ in 0..p.n_iter {
            self.starlet
                .analysis_into(sc.image.view(), sc.wt.view_mut(), &mut sc.ws)?;
            for b in 0..j_planes {
                let mut e = sc.e.index_axis_mut(Axis(0), b);
                if b < fds {
                    e.fill(0.0);
                    continue;
                }
                Zip::from(&mut e)
                    .and(sc.wf.index_axis(Axis(0), b))
                    .and(sc.wt.index_axis(Axis(0), b))
                    .and(sc.support.index_axis(Axis(0), b))
                    .for_each(|e, &f, &t, &m| *e = if m { f - t } else { 0.0 });
            }
            Zip::from(sc.e.index_axis_mut(Axis(0), j_planes))
                .and(sc.wf.index_axis(Axis(0), j_planes))
                .and(sc.wt.index_axis(Axis(0), j_planes))
                .for_each(|e, &f, &t| *e = f - t);
            self.synthesise(sc.e.view(), sc.delta.view_mut(), &mut sc.ws)?;
            match self.switches.residual_update {
                ResidualUpdate::Full => sc.image += &sc.delta,
                ResidualUpdate::PositiveOnly => {
                    Zip::from(&mut sc.image)
                        .and(&sc.delta)
                        .for_each(|i, &d| *i += d.max(0.0));
                }
            }
        }
        if p.positivity {
            sc.image.mapv_inplace(|v| v.max(0.0));
        }
        Ok(())
    }
}
