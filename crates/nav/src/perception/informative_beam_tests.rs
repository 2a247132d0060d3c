use super::frontier_tests::{lidar, room};
use super::*;
use appraise_idiom::{AppraisalParams, information_gain, stream_rng};

const FROM: [f64; 2] = [0.5, 1.0];

#[test]
fn informative_beams_face_the_unknown_and_uniform_ones_do_not() {
    let g = room();
    let all_in = |p: &LidarPerception, seed: u64| {
        let mut rng = stream_rng(seed, 1);
        let mut out = Vec::new();
        (0..50).all(|_| {
            p.sample_information_contexts(6, &mut rng, &mut out);
            assert_eq!(out.len(), 6);
            let mut d = out.clone();
            d.sort();
            d.dedup();
            assert_eq!(d.len(), 6, "distinct beams");
            // A beam from FROM crosses unknown cells within 3 m iff it reaches x = 2 m.
            out.iter().all(|&k| (k as f64).to_radians().cos() > 0.49)
        })
    };
    let focused = lidar(&g).with_informative_beams(Some((
        FROM,
        InformativeBeams {
            reach: 1.0,
            uniform_share: 0.0,
        },
    )));
    assert!(all_in(&focused, 7));
    assert!(
        !all_in(&lidar(&g), 7),
        "the paper's uniform draw looks everywhere"
    );
    // Uniform share 1 is the uniform draw again (other random numbers, same distribution).
    let uniform = lidar(&g).with_informative_beams(Some((
        FROM,
        InformativeBeams {
            reach: 1.0,
            uniform_share: 1.0,
        },
    )));
    assert!(!all_in(&uniform, 7));
}

#[test]
fn information_gain_with_informative_beams_does_not_vanish() {
    let g = room();
    let params = AppraisalParams {
        info_gain_scale_factor: 1.0,
        ..AppraisalParams::paper_goal_seeking()
    };
    let z = SVector::<f64, 2>::new(FROM[0], FROM[1]);
    let gains = |p: &LidarPerception| -> Vec<f64> {
        let mut rng = stream_rng(11, 2);
        let mut ctx = Vec::new();
        (0..40)
            .map(|_| information_gain(&params, p, &z, &mut rng, &mut ctx))
            .collect()
    };
    let uniform = gains(&lidar(&g));
    let focused = gains(&lidar(&g).with_informative_beams(Some((
        FROM,
        InformativeBeams {
            reach: 1.0,
            uniform_share: 0.2,
        },
    ))));
    let zeros = |v: &[f64]| v.iter().filter(|&&x| x < 1e-9).count();
    assert!(zeros(&uniform) >= 3, "uniform: {uniform:?}");
    assert_eq!(zeros(&focused), 0, "informative: {focused:?}");
}
