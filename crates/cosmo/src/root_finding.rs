//! Bracketed root finding (Brent's method).

use wlmap_core::{Error, Result};

/// A root of `f` in the bracket [a, b] by Brent's method (Brent 1973, *Algorithms for
/// Minimization without Derivatives*, ch. 4): inverse quadratic interpolation or secant steps,
/// falling back to bisection whenever they do not shrink the bracket fast enough.
///
/// Stops when the bracket half-width is below `xtol` (absolute, plus 2 ulp of the iterate) or
/// `f` is exactly zero. Errors if `f(a)` and `f(b)` have the same sign, if `f` is not finite at
/// an iterate, or after 200 iterations.
pub fn brent(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, xtol: f64) -> Result<f64> {
    let (mut a, mut b) = (a, b);
    let (mut fa, mut fb) = (f(a), f(b));
    if !(fa.is_finite() && fb.is_finite()) {
        return Err(Error::Numerical(format!(
            "brent: function not finite at the bracket ends [{a}, {b}]"
        )));
    }
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(Error::Numerical(format!(
            "brent: no sign change on [{a}, {b}] (f = {fa}, {fb})"
        )));
    }
    // c is the previous iterate with f(c) of opposite sign to f(b); b is the best estimate.
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Interpolation step: secant if a == c, else inverse quadratic.
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
        if !fb.is_finite() {
            return Err(Error::Numerical(format!(
                "brent: function not finite at {b}"
            )));
        }
    }
    Err(Error::Numerical(
        "brent: no convergence in 200 iterations".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_the_cube_root_of_two() {
        let mut calls = 0;
        let r = brent(
            |x| {
                calls += 1;
                x * x * x - 2.0
            },
            0.0,
            3.0,
            1e-14,
        )
        .unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-14);
        assert!(
            calls < 40,
            "superlinear convergence expected, got {calls} calls"
        );
    }

    #[test]
    fn brent_rejects_a_bracket_without_sign_change() {
        assert!(brent(|x| x * x + 1.0, -1.0, 1.0, 1e-12).is_err());
    }

    #[test]
    fn brent_handles_a_step_function_by_bisection() {
        let r = brent(|x| if x < 0.3 { -1.0 } else { 1.0 }, 0.0, 1.0, 1e-12).unwrap();
        assert!((r - 0.3).abs() < 1e-12);
    }
}
