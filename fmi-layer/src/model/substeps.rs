//! The internal steps of a Co-Simulation step for a model core that integrates its states itself
//! with a fixed-step method (the vehicle bodies' RK4) and whose right-hand side has kinks at known
//! times (a road's edges, where it goes like sqrt(|t - kink|)): written once for every such model.
//! No FMI in it; a model calls it from [`super::Model::step`].

/// Geometric grading towards a kink: the pieces next to it are hs·2^-j, j = 0..=GRADING.
pub const GRADING: usize = 14;
/// The largest number of kinks inside one communication step.
pub const MAX_KINKS: usize = 6;

/// Calls `piece(a, b, n)` for the pieces of the step [t0, t1] in order: the step is cut at every
/// kink inside it; next to a kink at either end of a cut (or within 1e-6·hs of one: a host's
/// communication time may be a sum of steps that misses the kink's time by a few ulps) the cut is
/// graded geometrically towards it (hs·2^-j, j = GRADING..0), so that a fixed-step method's
/// error in the singular first interval is negligible; elsewhere a piece is at most hs long, and
/// `n = ceil((b - a)/hs)` (at least 1) is the number of equal steps to take over it. Refused with a
/// message when more than [`MAX_KINKS`] kinks lie inside the step.
pub fn for_each_piece(
    t0: f64,
    t1: f64,
    hs: f64,
    kinks: &[f64],
    mut piece: impl FnMut(f64, f64, u64),
) -> Result<(), String> {
    let near = 1e-6 * hs;
    let mut cuts = [t1; MAX_KINKS + 2];
    cuts[0] = t0;
    let mut n = 1;
    for &k in kinks {
        if k > t0 + near && k < t1 - near {
            if n > MAX_KINKS {
                return Err(format!(
                    "more than {MAX_KINKS} road kinks inside the step from t = {t0} s to {t1} s; use shorter communication steps"
                ));
            }
            cuts[n] = k;
            n += 1;
        }
    }
    cuts[n] = t1;
    cuts[..=n].sort_by(f64::total_cmp);
    let is_kink = |t: f64| kinks.iter().any(|k| (k - t).abs() <= near);
    for w in cuts[..=n].windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        let mut pts = [0.0f64; 2 * GRADING + 4];
        let mut m = 0;
        pts[m] = a;
        m += 1;
        for j in (0..=GRADING).rev() {
            let d = hs * 0.5f64.powi(j as i32);
            if is_kink(a) && a + d < b {
                pts[m] = a + d;
                m += 1;
            }
            if is_kink(b) && b - d > a {
                pts[m] = b - d;
                m += 1;
            }
        }
        pts[m] = b;
        m += 1;
        pts[..m].sort_by(f64::total_cmp);
        for q in pts[..m].windows(2) {
            if q[1] > q[0] {
                piece(q[0], q[1], ((q[1] - q[0]) / hs).ceil().max(1.0) as u64);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pieces(t0: f64, t1: f64, hs: f64, kinks: &[f64]) -> Vec<(f64, f64, u64)> {
        let mut out = Vec::new();
        for_each_piece(t0, t1, hs, kinks, |a, b, n| out.push((a, b, n))).unwrap();
        out
    }

    #[test]
    fn without_kinks_one_piece_of_equal_steps() {
        assert_eq!(pieces(0.0, 1e-3, 3e-4, &[]), vec![(0.0, 1e-3, 4)]);
    }

    #[test]
    fn a_kink_inside_cuts_the_step_and_is_graded_from_both_sides() {
        let hs = 1e-4;
        let p = pieces(0.0, 1e-3, hs, &[4e-4]);
        // contiguous, in order, from t0 to t1
        assert_eq!(p.first().unwrap().0, 0.0);
        assert_eq!(p.last().unwrap().1, 1e-3);
        for w in p.windows(2) {
            assert_eq!(w[0].1, w[1].0);
        }
        // the kink is a cut, and the pieces next to it are hs*2^-GRADING long
        let at = p.iter().position(|q| q.1 == 4e-4).unwrap();
        let smallest = hs * 0.5f64.powi(GRADING as i32);
        assert!((p[at].1 - p[at].0 - smallest).abs() < 1e-3 * smallest);
        assert!((p[at + 1].1 - p[at + 1].0 - smallest).abs() < 1e-3 * smallest);
        assert!(p.iter().all(|q| q.1 - q.0 <= hs * (1.0 + 1e-12) || q.2 > 1));
    }

    #[test]
    fn a_kink_a_few_ulps_off_the_end_grades_that_end() {
        let hs = 1e-4;
        let t1 = 0.1 + 2e-4;
        let kink = t1 * (1.0 + 4.0 * f64::EPSILON);
        let p = pieces(0.1, t1, hs, &[kink]);
        let last = p.last().unwrap();
        assert_eq!(last.1, t1);
        assert!(
            last.1 - last.0 < 1e-3 * hs,
            "the last piece is graded: {p:?}"
        );
    }

    #[test]
    fn too_many_kinks_are_refused_with_a_message() {
        let kinks: Vec<f64> = (1..=MAX_KINKS + 1).map(|i| i as f64 * 1e-4).collect();
        let e = for_each_piece(0.0, 1e-3, 1e-4, &kinks, |_, _, _| {}).unwrap_err();
        assert!(e.contains("more than 6 road kinks"), "{e}");
    }
}
