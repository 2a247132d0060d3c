use appraise_gridworld::{GridSpec, traverse_ray};
use proptest::prelude::*;

fn spec() -> GridSpec {
    GridSpec {
        width: 40,
        height: 30,
        resolution: 25.0,
        origin: [-0.4, 1.3],
    }
}

/// Distinct cells met by sampling the ray at a very fine step.
fn brute(spec: &GridSpec, o: [f64; 2], a: f64, range: f64) -> Vec<(i64, i64, f64)> {
    let mut out: Vec<(i64, i64, f64)> = Vec::new();
    let n = 200_000;
    for k in 0..=n {
        let t = range * k as f64 / n as f64;
        let c = spec.cell_of([o[0] + t * a.cos(), o[1] + t * a.sin()]);
        if out.last().is_none_or(|l| (l.0, l.1) != c) {
            out.push((c.0, c.1, t));
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn traversal_matches_fine_sampling(
        ox in -0.3f64..1.2, oy in 1.4f64..2.4, a in 0.0f64..std::f64::consts::TAU, range in 0.0f64..1.5
    ) {
        let s = spec();
        let mut got = Vec::new();
        traverse_ray(&s, [ox, oy], a, range, |x, y, t| { got.push((x, y, t)); true });
        // Cells outside the grid are not compared (the traversal may stop once it has left).
        let inside = |c: &(i64, i64, f64)| s.contains_cell(c.0, c.1);
        got.retain(inside);
        let mut want = brute(&s, [ox, oy], a, range);
        want.retain(inside);
        let step = range / 200_000.0;
        // Fine sampling can only miss cells cut within one sample step (corner grazes).
        let got_cells: Vec<_> = got.iter().map(|c| (c.0, c.1)).collect();
        for w in &want {
            prop_assert!(got_cells.contains(&(w.0, w.1)), "missing {:?}", w);
        }
        let mut wi = 0;
        for g in &got {
            if let Some(p) = want[wi..].iter().position(|w| (w.0, w.1) == (g.0, g.1)) {
                wi += p;
                prop_assert!((want[wi].2 - g.2).abs() <= step + 1e-9, "entry {:?} vs {:?}", g, want[wi]);
            } else {
                // A cell the sampler stepped over: only possible for a graze shorter than a step.
                prop_assert!(g.2 <= range + 1e-9);
            }
        }
        prop_assert!(got.len() <= want.len() + 2);
    }
}

#[test]
fn traversal_stops_when_asked_and_at_the_range() {
    let s = spec();
    let mut n = 0;
    traverse_ray(&s, [0.0, 2.0], 0.3, 10.0, |_, _, _| {
        n += 1;
        n < 5
    });
    assert_eq!(n, 5);
    // Axis-aligned: 1 m at 25 cells/m crosses 25 boundaries.
    let mut cells = Vec::new();
    traverse_ray(&s, [0.02, 2.02], 0.0, 1.0, |x, y, t| {
        cells.push((x, y, t));
        true
    });
    assert_eq!(cells.len(), 26);
    assert!(
        cells
            .windows(2)
            .all(|w| w[1].0 == w[0].0 + 1 && w[1].1 == w[0].1)
    );
    // Infinite range terminates once outside the grid.
    let mut m = 0;
    traverse_ray(&s, [0.0, 2.0], 1.0, f64::INFINITY, |_, _, _| {
        m += 1;
        true
    });
    assert!(m < 200);
}
