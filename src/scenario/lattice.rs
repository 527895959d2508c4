//! The cell-centred cubic lattice every body of the set-ups is cut from.

/// Most particles a set-up may ask for: beyond this a typo is likelier than
/// intent, and the memory would not fit the machines shatter targets.
pub const MAX_PARTICLES: usize = 50_000_000;

/// The points `(i + 1/2, j + 1/2, k + 1/2) spacing` within `radius` of the
/// origin, over the first `dim` axes (the others 0), in a fixed order
/// (i outermost). Cell-centred, so no point sits on a body's centre or on
/// a plane of symmetry through it. The spheres set-up asks in spacings
/// (`spacing = 1`), the collision bodies in metres.
pub(crate) fn cell_centred_ball(
    dim: usize,
    radius: f64,
    spacing: f64,
) -> impl Iterator<Item = [f64; 3]> {
    let n = (radius / spacing).ceil() as i64 + 1;
    let range = move |d: usize| if d < dim { -n..=n } else { 0..=0 };
    let at = move |d: usize, i: i64| {
        if d < dim {
            (i as f64 + 0.5) * spacing
        } else {
            0.0
        }
    };
    range(0)
        .flat_map(move |i| range(1).flat_map(move |j| range(2).map(move |k| (i, j, k))))
        .map(move |(i, j, k)| [at(0, i), at(1, j), at(2, k)])
        .filter(move |p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= radius)
}

/// The measure of a ball of radius `r` in `dim` dimensions (its length,
/// area or volume): the lattice points it holds, in units of the spacing.
pub(crate) fn ball_measure(dim: usize, r: f64) -> f64 {
    match dim {
        1 => 2.0 * r,
        2 => std::f64::consts::PI * r * r,
        _ => 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In 1D the points are the half-integers within the radius; in 3D the
    /// count approaches the ball's volume and the set is symmetric.
    #[test]
    fn the_ball_holds_the_cell_centres_within_its_radius() {
        let line: Vec<f64> = cell_centred_ball(1, 2.0, 1.0).map(|p| p[0]).collect();
        assert_eq!(line, [-1.5, -0.5, 0.5, 1.5]);
        let ball: Vec<[f64; 3]> = cell_centred_ball(3, 20.0, 1.0).collect();
        let volume = 4.0 / 3.0 * std::f64::consts::PI * 20f64.powi(3);
        assert!(
            (ball.len() as f64 / volume - 1.0).abs() < 0.01,
            "{}",
            ball.len()
        );
        let sum = ball
            .iter()
            .fold([0.0; 3], |s, p| [s[0] + p[0], s[1] + p[1], s[2] + p[2]]);
        assert_eq!(sum, [0.0; 3]);
        // In metres: the same points scaled.
        let metres: Vec<[f64; 3]> = cell_centred_ball(3, 20.0 * 35e3, 35e3).collect();
        assert_eq!(metres.len(), ball.len());
        assert_eq!(metres[0], ball[0].map(|c| c * 35e3));
    }
}
