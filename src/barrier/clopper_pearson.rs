//! The exact one-sided binomial upper confidence limit (Clopper and Pearson,
//! Biometrika 26, 1934): the `confidence` quantile of Beta(x + 1, n - x), by
//! bisection on the regularized incomplete beta function (continued
//! fraction, Numerical Recipes section 6.4; log-gamma by Lanczos'
//! approximation). Every statistical verdict's bound comes from here.

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, 9 terms; relative error ~1e-15).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (k, c) in C.iter().enumerate().skip(1) {
        a += c / (x + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction for the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..10_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function `I_x(a, b)`, `a, b > 0`.
pub fn regularized_incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// The exact one-sided upper confidence bound on a failure probability after
/// `failures` in `n` trials: the `confidence` quantile of Beta(failures + 1, n - failures).
/// 1 when nothing was checked or every trial failed.
pub fn clopper_pearson_upper(failures: u64, n: u64, confidence: f64) -> f64 {
    if n == 0 || failures >= n {
        return 1.0;
    }
    let (a, b) = ((failures + 1) as f64, (n - failures) as f64);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if regularized_incomplete_beta(mid, a, b) < confidence {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clopper_pearson_with_no_failures_is_closed_form() {
        for &n in &[1u64, 10, 100, 1000, 100_000] {
            for &conf in &[0.9, 0.95, 0.99] {
                let exact = 1.0 - (1.0f64 - conf).powf(1.0 / n as f64);
                let got = clopper_pearson_upper(0, n, conf);
                assert!((got - exact).abs() <= 1e-9 * exact.max(1e-12), "n {n} conf {conf}: {got} vs {exact}");
            }
        }
        assert_eq!(clopper_pearson_upper(5, 5, 0.95), 1.0);
        assert_eq!(clopper_pearson_upper(0, 0, 0.95), 1.0);
    }

    #[test]
    fn clopper_pearson_matches_binomial_tail() {
        // The bound p satisfies P(X <= x | n, p) = 1 - conf.
        for &(x, n) in &[(1u64, 10u64), (3, 50), (10, 1000)] {
            let p = clopper_pearson_upper(x, n, 0.95);
            let mut cdf = 0.0;
            let mut term = (1.0 - p).powi(n as i32);
            for k in 0..=x {
                cdf += term;
                term *= (n - k) as f64 / (k + 1) as f64 * p / (1.0 - p);
            }
            assert!((cdf - 0.05).abs() < 1e-9, "x {x} n {n}: p {p}, tail {cdf}");
        }
        // Known value: 1 failure of 10 at 95%: 0.3941633...
        assert!((clopper_pearson_upper(1, 10, 0.95) - 0.394_163_3).abs() < 1e-6);
    }
}
