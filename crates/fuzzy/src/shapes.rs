//! The formulas of the smooth shapes fuzzylite adds to the classic ones (ZShape, SShape,
//! PiShape, Cosine, Spike, SemiEllipse, Concave, the sigmoid and Gaussian pairs), written as
//! fuzzylite 7 and pyfuzzylite 8 evaluate them, so that an engine using them gives fuzzylite's
//! outputs. Each returns a degree in `[0, 1]` for finite `x` and parameters that pass
//! [`Membership::check`](crate::Membership::check).

/// fuzzylite's `SShape`: 0 up to `s`, `2((x - s)/(e - s))^2` up to the midpoint,
/// `1 - 2((x - e)/(e - s))^2` up to `e`, then 1.
#[inline]
pub(crate) fn s_shape(s: f64, e: f64, x: f64) -> f64 {
    if x <= s {
        0.0
    } else if x <= 0.5 * (s + e) {
        let t = (x - s) / (e - s);
        2.0 * t * t
    } else if x < e {
        let t = (x - e) / (e - s);
        1.0 - 2.0 * t * t
    } else {
        1.0
    }
}

/// fuzzylite's `ZShape`: 1 up to `s`, `1 - 2((x - s)/(e - s))^2` before the midpoint,
/// `2((x - e)/(e - s))^2` before `e`, then 0.
#[inline]
pub(crate) fn z_shape(s: f64, e: f64, x: f64) -> f64 {
    if x <= s {
        1.0
    } else if x < 0.5 * (s + e) {
        let t = (x - s) / (e - s);
        1.0 - 2.0 * t * t
    } else if x < e {
        let t = (x - e) / (e - s);
        2.0 * t * t
    } else {
        0.0
    }
}

/// fuzzylite's `Cosine`: `(1 + cos(2π(x - c)/w)) / 2` on `[c - w/2, c + w/2]`, 0 elsewhere.
#[inline]
pub(crate) fn cosine(c: f64, w: f64, x: f64) -> f64 {
    if x == c {
        // Also where a subnormal width would make the phase 0 * inf.
        return 1.0;
    }
    if x >= c - 0.5 * w && x <= c + 0.5 * w {
        let phase = 2.0 / w * std::f64::consts::PI * (x - c);
        if phase.is_finite() {
            0.5 * (1.0 + phase.cos())
        } else {
            0.0
        }
    } else {
        0.0
    }
}

/// fuzzylite's `Spike`: `exp(-|10 (x - c) / w|)`.
#[inline]
pub(crate) fn spike(c: f64, w: f64, x: f64) -> f64 {
    if x == c {
        // Also where a subnormal width would make the exponent 0 * inf.
        return 1.0;
    }
    (-(10.0 / w * (x - c)).abs()).exp()
}

/// fuzzylite's `SemiEllipse` over `[min(s, e), max(s, e)]`: `sqrt(r^2 - (x - c)^2) / r` with
/// centre `c` and radius `r`, 0 outside. Rounding can make the radicand a hair negative at
/// the ends, where fuzzylite gives NaN; this gives 0 there, the limit.
#[inline]
pub(crate) fn semi_ellipse(start: f64, end: f64, x: f64) -> f64 {
    let (s, e) = (start.min(end), start.max(end));
    let r = (e - s) / 2.0;
    let c = s + r;
    if x >= s && x <= e {
        ((r * r - (x - c) * (x - c)).max(0.0)).sqrt() / r
    } else {
        0.0
    }
}

/// fuzzylite's `Concave`: rising towards 1 at `e` when `i <= e` (`(e - i) / (2e - i - x)`
/// before `e`), falling from 1 at `e` when `i > e` (`(i - e) / (i - 2e + x)` after `e`), 1
/// elsewhere; the degree is 1/2 at the inflection `i`.
#[inline]
pub(crate) fn concave(i: f64, e: f64, x: f64) -> f64 {
    if i <= e && x < e {
        (e - i) / (2.0 * e - i - x)
    } else if i >= e && x > e {
        (i - e) / (i - 2.0 * e + x)
    } else {
        1.0
    }
}

/// The logistic `1 / (1 + exp(-slope (x - inflection)))`.
#[inline]
pub(crate) fn sigmoid(inflection: f64, slope: f64, x: f64) -> f64 {
    1.0 / (1.0 + (-slope * (x - inflection)).exp())
}

/// `exp(-(x - mean)^2 / (2 sigma^2))`.
#[inline]
pub(crate) fn gaussian(mean: f64, sigma: f64, x: f64) -> f64 {
    let z = (x - mean) / sigma;
    (-0.5 * z * z).exp()
}

/// fuzzylite's `GaussianProduct`: the left Gaussian before `mean_a`, the right one after
/// `mean_b`, their product where both apply, 1 between.
#[inline]
pub(crate) fn gaussian_product(
    mean_a: f64,
    sigma_a: f64,
    mean_b: f64,
    sigma_b: f64,
    x: f64,
) -> f64 {
    let a = if x < mean_a {
        gaussian(mean_a, sigma_a, x)
    } else {
        1.0
    };
    let b = if x > mean_b {
        gaussian(mean_b, sigma_b, x)
    } else {
        1.0
    };
    a * b
}

/// fuzzylite's `Arc`: with `r = e - s` the circle of radius `|r|` centred at `e`, from 0 at
/// `s` to 1 at `e`; 1 beyond `e`, 0 before `s`. The radicand is kept non-negative (rounding
/// at `s`).
#[inline]
pub(crate) fn arc(s: f64, e: f64, x: f64) -> f64 {
    let r = e - s;
    let between = if s < e {
        s <= x && x <= e
    } else {
        e <= x && x <= s
    };
    if between {
        (r * r - (x - e) * (x - e)).max(0.0).sqrt() / r.abs()
    } else if (s < e && x > e) || (s > e && x < e) {
        1.0
    } else {
        0.0
    }
}
