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

/// A grid of free rooms with random walls and unknown patches.
fn rooms(seed: u64) -> appraise_gridworld::OccupancyGrid {
    use appraise_gridworld::{FREE, OCCUPIED, OccupancyGrid, UNKNOWN};
    let spec = GridSpec {
        width: 90,
        height: 70,
        resolution: 25.0,
        origin: [-0.4, 1.3],
    };
    let mut g = OccupancyGrid::filled(spec, FREE);
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407)
        | 1;
    let mut next = move |n: u64| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x % n
    };
    for _ in 0..12 {
        let (cx, cy) = (next(90) as usize, next(70) as usize);
        let (w, h) = (1 + next(12) as usize, 1 + next(12) as usize);
        let v = [OCCUPIED, UNKNOWN, 0.3][next(3) as usize];
        for iy in cy..(cy + h).min(70) {
            for ix in cx..(cx + w).min(90) {
                g.set(ix, iy, v);
            }
        }
    }
    g
}

#[test]
fn free_distance_is_the_chebyshev_distance_to_the_nearest_cell_not_free() {
    use appraise_gridworld::FreeDistance;
    for seed in 0..4 {
        let g = rooms(seed);
        let (w, h) = (g.spec.width as i64, g.spec.height as i64);
        for focus in [None, Some(([0.9, 2.1], 0.5))] {
            let d = FreeDistance::of(&g, focus);
            let (x0, y0, x1, y1) = match focus {
                None => (0, 0, w, h),
                Some((c, r)) => {
                    let (cx, cy) = g.spec.cell_of(c);
                    let rc = (r * 25.0f64).ceil() as i64;
                    (cx - rc, cy - rc, cx + rc + 1, cy + rc + 1)
                }
            };
            let not_free =
                |x: i64, y: i64| x < x0 || y < y0 || x >= x1 || y >= y1 || g.get_i64(x, y) > 0.0;
            for iy in -2..h + 2 {
                for ix in -2..w + 2 {
                    let want = if not_free(ix, iy) {
                        0
                    } else {
                        (1..)
                            .find(|&r: &i64| {
                                (-r..=r).any(|dy| (-r..=r).any(|dx| not_free(ix + dx, iy + dy)))
                            })
                            .unwrap()
                            .min(255) as u8
                    };
                    assert_eq!(
                        d.get(ix, iy),
                        want,
                        "seed {seed} {focus:?} cell ({ix}, {iy})"
                    );
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    /// Skipping known-free cells visits exactly the other cells of the plain traversal, in order,
    /// with the same entry distances (to rounding), and stops where it stops.
    #[test]
    fn skipping_free_cells_visits_the_other_cells_of_the_plain_traversal(
        seed in 0u64..8, ox in -0.6f64..3.4, oy in 1.1f64..4.3,
        a in 0.0f64..std::f64::consts::TAU, range in 0.0f64..3.0, stop_after in 0usize..6,
        focused in any::<bool>()
    ) {
        use appraise_gridworld::{FreeDistance, traverse_ray_skipping_free};
        let g = rooms(seed);
        let free = FreeDistance::of(&g, focused.then_some(([1.5, 2.5], 1.0)));
        let mut want = Vec::new();
        traverse_ray(&g.spec, [ox, oy], a, range, |x, y, t| {
            if g.get_i64(x, y) <= 0.0 {
                return true;
            }
            want.push((x, y, t));
            want.len() <= stop_after
        });
        let mut got = Vec::new();
        traverse_ray_skipping_free(&g.spec, [ox, oy], a.sin_cos(), range, &free, |x, y, t| {
            if g.get_i64(x, y) <= 0.0 {
                return true;
            }
            got.push((x, y, t));
            got.len() <= stop_after
        });
        prop_assert_eq!(got.len(), want.len(), "{:?} vs {:?}", got, want);
        for (g, w) in got.iter().zip(&want) {
            prop_assert_eq!((g.0, g.1), (w.0, w.1));
            prop_assert!((g.2 - w.2).abs() < 1e-9, "{:?} vs {:?}", g, w);
        }
    }
}

#[test]
fn a_focus_outside_the_grid_or_degenerate_gives_an_empty_window() {
    use appraise_gridworld::{FreeDistance, traverse_ray_skipping_free};
    let g = rooms(3);
    for focus in [
        ([-50.0, -50.0], 1.0),
        ([0.9, 2.1], f64::NAN),
        ([0.9, 2.1], -1.0),
        ([0.9, 2.1], f64::INFINITY),
    ] {
        let d = FreeDistance::of(&g, Some(focus));
        let mut plain = Vec::new();
        traverse_ray(&g.spec, [0.5, 2.0], 0.7, 2.0, |x, y, t| {
            if g.get_i64(x, y) > 0.0 {
                plain.push((x, y, t));
            }
            true
        });
        let mut skipping = Vec::new();
        traverse_ray_skipping_free(&g.spec, [0.5, 2.0], 0.7f64.sin_cos(), 2.0, &d, |x, y, t| {
            if g.get_i64(x, y) > 0.0 {
                skipping.push((x, y, t));
            }
            true
        });
        assert_eq!(plain.len(), skipping.len(), "{focus:?}");
        for (a, b) in plain.iter().zip(&skipping) {
            assert_eq!((a.0, a.1), (b.0, b.1));
            assert!((a.2 - b.2).abs() < 1e-9);
        }
    }
    assert_eq!(
        FreeDistance::of(&g, Some(([-50.0, -50.0], 1.0))).get(0, 0),
        0
    );
}
