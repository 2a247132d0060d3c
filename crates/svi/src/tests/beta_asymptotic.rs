//! The Beta guide's asymptotic derivatives (against the quadrature and mpmath), Stirling's
//! `ln B` and the shared-logarithm digamma.

use crate::*;
use appraise_idiom::stream_rng;

/// `(∂z/∂α, ∂z/∂β) = −(∂F/∂α, ∂F/∂β) / q(z)` from the 32-node quadrature: the reference of the
/// asymptotic derivatives' tests.
fn quadrature_reparam(a: f64, b: f64, z: f64) -> [f64; 2] {
    let c = BetaFamily::cdf_shape_derivatives(a, b, z);
    let ln_q =
        (a - 1.0) * z.ln() + (b - 1.0) * (1.0 - z).ln() - statrs::function::beta::ln_beta(a, b);
    let q = ln_q.exp();
    [-c[0] / q, -c[1] / q]
}

/// The uniform asymptotic expansion (`guide.asymptotic_derivatives`) gives the reparameterisation
/// derivatives `∂z/∂α = −(∂F/∂α) / q(z)` of the 32-node quadrature to within `0.05 / min(α, β)²`
/// of their size (2e-5 at 50, 8e-7 at 200), over shapes from [`ASYMPTOTIC_MIN_SHAPE`] to 30000
/// (even and skewed) and samples within ±5 standard deviations, including the interpolated band
/// around the mean and its edges.
#[test]
fn asymptotic_beta_derivatives_match_the_quadrature() {
    let worst = worst_expansion_error_against_quadrature(
        &[
            (ASYMPTOTIC_MIN_SHAPE, ASYMPTOTIC_MIN_SHAPE),
            (ASYMPTOTIC_MIN_SHAPE, 2000.0),
            (60.0, 200.0),
            (200.0, 200.0),
            (500.0, 500.0),
            (200.0, 4000.0),
            (900.0, 300.0),
            (4000.0, 2500.0),
            (30000.0, 20000.0),
        ],
        &(-50..=50)
            .map(|k| 0.1 * k as f64)
            .chain([-2.1e-3, -1.9e-3, -1e-6, 0.0, 1e-6, 1.9e-3, 2.1e-3, 0.013])
            .collect::<Vec<_>>(),
        0.05,
    );
    assert!(worst < 1.0, "worst error {worst} times the bound");
    // Finite over the whole clamped range of samples, even far out in the tails.
    for (a, b) in [(50.0, 50.0), (50.0, 30000.0), (30000.0, 50.0), (1e6, 1e6)] {
        for z in [
            1e-12,
            1e-6,
            0.01,
            0.3,
            0.5,
            0.7,
            0.99,
            1.0 - 1e-6,
            1.0 - 1e-12,
        ] {
            let d = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
            assert!(
                d[0].is_finite() && d[1].is_finite(),
                "({a}, {b}) at {z}: {d:?}"
            );
        }
    }
}

/// With `asymptotic_derivatives` the guide takes the same random draws and gives the same sample
/// and `log q`; the derivatives come from the expansion when both shapes are at least
/// [`ASYMPTOTIC_MIN_SHAPE`], and are the quadrature's bit for bit below it.
#[test]
fn asymptotic_beta_derivatives_only_change_the_derivatives_of_large_shapes() {
    let exact = BetaFamily::new(500.0);
    let fast = BetaFamily {
        asymptotic_derivatives: true,
        ..exact
    };
    for (theta, large) in [
        ([6.2, 6.2], true),
        ([7.0, 5.5], true),
        ([4.0, 6.0], true),
        ([3.9, 3.8], false),
        ([2.0, 0.5], false),
    ] {
        let mut a = stream_rng(11, 2);
        let mut b = a.clone();
        let (s, lq) = exact.sample_with_log_prob(theta, &mut a);
        let (f, flq) = fast.sample_with_log_prob(theta, &mut b);
        assert_eq!(s.z, f.z);
        assert_eq!((lq.d_theta, lq.d_z), (flq.d_theta, flq.d_z));
        // `ln B(α, β)` from Stirling's series on the asymptotic path: `log q` to rounding.
        assert!((lq.value - flq.value).abs() <= 1e-12 * lq.value.abs().max(1.0));
        assert_eq!(rand::Rng::next_u64(&mut a), rand::Rng::next_u64(&mut b));
        if large {
            assert_ne!(s.dz, f.dz, "{theta:?}");
            for i in 0..2 {
                assert!(
                    (s.dz[i] - f.dz[i]).abs() <= 2e-5 * s.dz[i].abs(),
                    "{theta:?}"
                );
            }
        } else {
            assert_eq!(s.dz, f.dz, "{theta:?}");
        }
    }
    // The configuration's family is this one.
    let mut cfg = SviConfig::paper();
    cfg.guide = GuideFamily::Beta {
        init_concentration: 500.0,
        quadrature_nodes: 32,
        asymptotic_derivatives: true,
        asymptotic_min_shape: ASYMPTOTIC_MIN_SHAPE,
    };
    cfg.validate(2).unwrap();
    let from_cfg = cfg.guide.family().sample([6.2, 6.2], &mut stream_rng(1, 1));
    assert_eq!(from_cfg, fast.sample([6.2, 6.2], &mut stream_rng(1, 1)));
    assert_ne!(from_cfg, exact.sample([6.2, 6.2], &mut stream_rng(1, 1)));
    // `asymptotic_min_shape` moves the threshold: shapes 12.2 and 20.1 take the expansion from
    // 10 on, not at the default 50.
    let theta = [12.2f64.ln(), 20.1f64.ln()];
    let from10 = BetaFamily {
        asymptotic_min_shape: 10.0,
        ..fast
    };
    let plain = exact.sample(theta, &mut stream_rng(3, 1));
    assert_eq!(fast.sample(theta, &mut stream_rng(3, 1)), plain);
    let moved = from10.sample(theta, &mut stream_rng(3, 1));
    assert_eq!(moved.z, plain.z);
    assert_ne!(moved.dz, plain.dz);
    for i in 0..2 {
        assert!((moved.dz[i] - plain.dz[i]).abs() <= 7e-4 * plain.dz[i].abs());
    }
    // Below 3 the expansion is not checked, so a configuration may not ask for it.
    for bad in [2.9, f64::NAN, f64::INFINITY] {
        cfg.guide = GuideFamily::Beta {
            init_concentration: 500.0,
            quadrature_nodes: 32,
            asymptotic_derivatives: true,
            asymptotic_min_shape: bad,
        };
        let err = cfg.validate(2).unwrap_err().to_string();
        assert!(err.contains("guide.asymptotic_min_shape"), "{err}");
    }
}

/// From shape 8 on (where the quadrature, the reference here, stops handing over to finite
/// differences) the expansion's relative error is below `0.07 / min(α, β)²` (9e-4 at 8, 5e-4 at 10, 2e-4 at 20), over even and skewed shapes and
/// samples within ±4 standard deviations; from 50 on the tighter `0.05 / min²` of the test above
/// holds.
#[test]
fn asymptotic_beta_derivatives_hold_from_shape_eight() {
    let worst = worst_expansion_error_against_quadrature(
        &[
            (8.0, 8.0),
            (8.0, 40.0),
            (8.0, 400.0),
            (30.0, 8.0),
            (10.0, 10.0),
            (12.0, 3000.0),
            (20.0, 20.0),
            (20.0, 90.0),
            (35.0, 500.0),
        ],
        &(-40..=40)
            .map(|k| 0.1 * k as f64)
            .chain([-1e-6, 1e-6, 0.0021])
            .collect::<Vec<_>>(),
        0.07,
    );
    assert!(worst < 1.0, "worst error {worst} times the bound");
}

/// The largest relative error of the asymptotic derivatives against the 32-node quadrature, in
/// units of the bound `coefficient / min(α, β)²`, over the shapes `(α, β)` and the samples
/// `offsets` standard deviations from each mean (those outside `[1e-9, 1 − 1e-9]` left out);
/// every derivative must be finite.
fn worst_expansion_error_against_quadrature(
    shapes: &[(f64, f64)],
    offsets: &[f64],
    coefficient: f64,
) -> f64 {
    let mut worst: f64 = 0.0;
    for &(a, b) in shapes {
        let mean = a / (a + b);
        let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
        let bound = coefficient / (a.min(b) * a.min(b));
        for &k in offsets {
            let z = mean + k * sd;
            if !(1e-9..=1.0 - 1e-9).contains(&z) {
                continue;
            }
            let exact = quadrature_reparam(a, b, z);
            let approx = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
            for i in 0..2 {
                assert!(approx[i].is_finite(), "({a}, {b}) at {k} sd");
                worst = worst.max((approx[i] - exact[i]).abs() / exact[i].abs() / bound);
            }
        }
    }
    worst
}

/// `(α, β, z, ∂z/∂α, ∂z/∂β)` at shapes 3-200, from mpmath at 30 digits:
/// `∂z/∂α = −(∂I_z(α, β)/∂α) / q(z)` with `mpmath.diff` of `mpmath.betainc(α, β, 0, z,
/// regularized=True)` and `q` the Beta density; `z` at −3 to +4 standard deviations from the mean
/// (rounded to 6 digits), even and skewed shapes.
#[allow(clippy::excessive_precision)]
#[rustfmt::skip]
const MPMATH_REPARAM: [[f64; 5]; 122] = [
    [3.0, 3.0, 0.122036, 0.07280631673061143, -0.03000186932413207],
    [3.0, 3.0, 0.311018, 0.0995431608661825, -0.06808686078165481],
    [3.0, 3.0, 0.443305, 0.09743125953972123, -0.08727300730347218],
    [3.0, 3.0, 0.500208, 0.09315381174869423, -0.09319132918490625],
    [3.0, 3.0, 0.594491, 0.08252017351465521, -0.0992467619794396],
    [3.0, 3.0, 0.783473, 0.05043970190431202, -0.09206127117168471],
    [3.0, 3.0, 0.972456, 0.0071005064271734844, -0.029291171753249367],
    [3.0, 18.0, 0.0682524, 0.032049183975840785, -0.0034753301349989005],
    [3.0, 18.0, 0.120476, 0.04121547029374242, -0.005960263149446046],
    [3.0, 18.0, 0.142939, 0.04384070909155481, -0.0069801364689461975],
    [3.0, 18.0, 0.180159, 0.04702786374300545, -0.008602282414873534],
    [3.0, 18.0, 0.254764, 0.05031169147815608, -0.011584856924285781],
    [3.0, 18.0, 0.329369, 0.050748860284514474, -0.014177791687969472],
    [3.0, 18.0, 0.441276, 0.047826228198949126, -0.017236561397993157],
    [3.0, 200.0, 0.00633012, 0.0032842058041495543, -3.139392902359428e-05],
    [3.0, 200.0, 0.0122439, 0.0046806989690437876, -6.0542093332652314e-05],
    [3.0, 200.0, 0.0147876, 0.005140008963721278, -7.302559208848992e-05],
    [3.0, 200.0, 0.0190024, 0.005787816588402424, -9.363835716084262e-05],
    [3.0, 200.0, 0.0274506, 0.006804802269821728, -0.00013468362272689137],
    [3.0, 200.0, 0.0358988, 0.007583627468798084, -0.00017536435887888926],
    [3.0, 200.0, 0.0485711, 0.008478102109679603, -0.0002356949556066495],
    [7.5, 3.0, 0.314641, 0.04417498683978902, -0.049418692942906094],
    [7.5, 3.0, 0.447856, 0.04339316647069938, -0.06390563747180426],
    [7.5, 3.0, 0.581071, 0.03785971440812759, -0.07292769329007046],
    [7.5, 3.0, 0.674321, 0.0317981929558048, -0.07485713232043184],
    [7.5, 3.0, 0.714432, 0.0287171229707845, -0.07422803220246522],
    [7.5, 3.0, 0.780893, 0.023045392514792512, -0.07067661630451802],
    [7.5, 3.0, 0.914108, 0.009765609363242549, -0.048460098640690556],
    [4.0, 4.0, 0.166667, 0.061404411941763326, -0.02909619354882705],
    [4.0, 4.0, 0.333333, 0.07312719628584187, -0.052305788452918243],
    [4.0, 4.0, 0.45, 0.0707970975916762, -0.06419345909368157],
    [4.0, 4.0, 0.500183, 0.0679452976933098, -0.06796959153784789],
    [4.0, 4.0, 0.583333, 0.061217030289692845, -0.07212131284104718],
    [4.0, 4.0, 0.75, 0.041522658683579364, -0.07007647364117682],
    [4.0, 4.0, 0.916667, 0.01520660381678785, -0.04370749717515688],
    [4.0, 24.0, 0.0128975, 0.00875795836598907, -0.000503541730430388],
    [4.0, 24.0, 0.0778773, 0.02519775614684616, -0.002939871976006797],
    [4.0, 24.0, 0.123363, 0.0306499274239514, -0.004540867579311398],
    [4.0, 24.0, 0.142929, 0.032301879897712535, -0.0052017822907927036],
    [4.0, 24.0, 0.175347, 0.034388481594328155, -0.0062586334044161356],
    [4.0, 24.0, 0.240327, 0.03676808411495657, -0.00822652697866495],
    [4.0, 24.0, 0.305307, 0.03743809695658573, -0.00997885591346769],
    [4.0, 24.0, 0.402776, 0.036233206085586216, -0.01215680390480166],
    [4.0, 200.0, 0.000240596, 0.00027478782321223923, -1.193918277263493e-06],
    [4.0, 200.0, 0.00992422, 0.003532297078432126, -4.9008622516590125e-05],
    [4.0, 200.0, 0.0167028, 0.004639687580733952, -8.220040259249883e-05],
    [4.0, 200.0, 0.0196185, 0.005019791309249047, -9.640626225967518e-05],
    [4.0, 200.0, 0.0244497, 0.00556577621156282, -0.00011985024844788928],
    [4.0, 200.0, 0.0341333, 0.006441122266421828, -0.00016648383924335803],
    [4.0, 200.0, 0.0438169, 0.007122376681781534, -0.00021263674492214208],
    [4.0, 200.0, 0.0583423, 0.007911830151562684, -0.0002809541155450358],
    [10.0, 4.0, 0.364359, 0.03300460416145019, -0.04055734165998981],
    [10.0, 4.0, 0.481001, 0.031400410101771144, -0.048896426065033784],
    [10.0, 4.0, 0.597643, 0.02731302331096712, -0.0539462552477823],
    [10.0, 4.0, 0.679293, 0.02325687166879362, -0.0549006670120395],
    [10.0, 4.0, 0.714414, 0.0212475229148151, -0.0544739998838357],
    [10.0, 4.0, 0.772607, 0.01759757534133707, -0.05236986080972638],
    [10.0, 4.0, 0.889249, 0.00918706324075666, -0.040395162775261194],
    [5.5, 5.5, 0.0669873, 0.02755963666486118, -0.008741932936340183],
    [5.5, 5.5, 0.211325, 0.04768870479344636, -0.02551413812186537],
    [5.5, 5.5, 0.355662, 0.052101516744721604, -0.038982897578619675],
    [5.5, 5.5, 0.456699, 0.05011097408506629, -0.04601202856268081],
    [5.5, 5.5, 0.500159, 0.04829895535310522, -0.048314064250985424],
    [5.5, 5.5, 0.572169, 0.04423173840758052, -0.051016502141686425],
    [5.5, 5.5, 0.716506, 0.032705592851979534, -0.05118682265067749],
    [5.5, 5.5, 0.860844, 0.017500927974150874, -0.04057810923677376],
    [5.5, 33.0, 0.0315023, 0.011125397282418308, -0.0008814871448844543],
    [5.5, 33.0, 0.0871797, 0.0190360518918075, -0.002369050651916671],
    [5.5, 33.0, 0.126154, 0.022155497741854744, -0.0033543483170529937],
    [5.5, 33.0, 0.142918, 0.023151753250266815, -0.0037633626363602446],
    [5.5, 33.0, 0.170696, 0.024459748549745593, -0.004420862633034876],
    [5.5, 33.0, 0.226373, 0.026094819130102816, -0.0056595313216543375],
    [5.5, 33.0, 0.282051, 0.02676062453821514, -0.006786021183734099],
    [5.5, 33.0, 0.365567, 0.026467218177480472, -0.008245439212568201],
    [5.5, 200.0, 0.00430168, 0.0017440687638955413, -2.1224744625428194e-05],
    [5.5, 200.0, 0.0155328, 0.003719430351829479, -7.620718128063067e-05],
    [5.5, 200.0, 0.0233946, 0.004583392410701927, -0.00011431980050508461],
    [5.5, 200.0, 0.0267763, 0.004890740872432363, -0.00013061792501467047],
    [5.5, 200.0, 0.0323796, 0.005339653886338729, -0.0001574955324156704],
    [5.5, 200.0, 0.0436107, 0.006073746178642997, -0.0002108859715600745],
    [5.5, 200.0, 0.0548419, 0.006653761308920404, -0.0002636270232688222],
    [5.5, 200.0, 0.0716886, 0.007330916870606072, -0.0003415026370120839],
    [13.75, 5.5, 0.413116, 0.023527083277839655, -0.03167003788575541],
    [13.75, 5.5, 0.513506, 0.0219381023660133, -0.03616570064986313],
    [13.75, 5.5, 0.613896, 0.019120709754727388, -0.03878982704588145],
    [13.75, 5.5, 0.684169, 0.016534138681690208, -0.03919479052036072],
    [13.75, 5.5, 0.714396, 0.015282576917093353, -0.03891659701817418],
    [13.75, 5.5, 0.764481, 0.013038274684965176, -0.037723065645072086],
    [13.75, 5.5, 0.86487, 0.007950560770659724, -0.03153831176304036],
    [13.75, 5.5, 0.96526, 0.0021555376613902897, -0.015156943950921839],
    [7.0, 7.0, 0.112702, 0.028540196085925406, -0.011135076114619679],
    [7.0, 7.0, 0.241801, 0.0384662110741322, -0.022206334602958618],
    [7.0, 7.0, 0.370901, 0.0403682364269935, -0.031147925808850476],
    [7.0, 7.0, 0.46127, 0.038739032769020715, -0.03588277048801717],
    [7.0, 7.0, 0.500142, 0.03745718003122803, -0.03746768421797817],
    [7.0, 7.0, 0.56455, 0.03467338907525026, -0.039407852719717654],
    [7.0, 7.0, 0.693649, 0.026969786423605403, -0.04014897644972904],
    [7.0, 7.0, 0.822749, 0.016912736689427926, -0.03486962530731886],
    [7.0, 42.0, 0.0438828, 0.010496421241166539, -0.0009558237319113922],
    [7.0, 42.0, 0.09337, 0.01529385224749497, -0.0019809327883365904],
    [7.0, 42.0, 0.128011, 0.017357184031304238, -0.0026636228130233284],
    [7.0, 42.0, 0.142912, 0.018039209366786307, -0.0029481107830512335],
    [7.0, 42.0, 0.167601, 0.018957931165256403, -0.0034069629343321285],
    [7.0, 42.0, 0.217088, 0.02017526964727922, -0.004277978010256423],
    [7.0, 42.0, 0.266575, 0.020763676418352507, -0.005080466012568426],
    [7.0, 42.0, 0.340806, 0.020788453090006924, -0.006145155732409053],
    [7.0, 200.0, 0.00875002, 0.0023131950823082085, -4.291951127681918e-05],
    [7.0, 200.0, 0.0212832, 0.003811781678350365, -0.00010373521452958742],
    [7.0, 200.0, 0.0300565, 0.00452839388735334, -0.00014583895431183083],
    [7.0, 200.0, 0.0338302, 0.004788731388266869, -0.0001638297621322204],
    [7.0, 200.0, 0.040083, 0.0051729582153114744, -0.0001934802599622287],
    [7.0, 200.0, 0.0526162, 0.005809188313591575, -0.0002523094602708343],
    [7.0, 200.0, 0.0651494, 0.00631654454197176, -0.0003103255898745701],
    [7.0, 200.0, 0.0839492, 0.006910925944046384, -0.0003958012293499158],
    [17.5, 7.0, 0.445904, 0.018090376092297765, -0.025894605335021924],
    [17.5, 7.0, 0.535364, 0.016728837500099073, -0.028694091580637765],
    [17.5, 7.0, 0.624825, 0.014640529529973755, -0.03027547392190657],
    [17.5, 7.0, 0.687448, 0.012806446871186284, -0.030467554868785805],
    [17.5, 7.0, 0.714384, 0.011932177435766737, -0.03026658898072028],
    [17.5, 7.0, 0.759016, 0.010377912178139836, -0.02948375729537458],
    [17.5, 7.0, 0.848477, 0.006894351549079008, -0.025684061801367807],
    [17.5, 7.0, 0.937937, 0.0029645505208969317, -0.016729349334915267],
];

/// From [`MIN_ASYMPTOTIC_SHAPE`] (3) on, the expansion is within `0.08 / min(α, β)²` of the
/// mpmath values (6e-3 at 3, 2e-3 at 5.5, 1e-3 at 7); the 32-node quadrature (finite
/// differences below shape 8) is within 1e-6 of them at these points.
#[test]
fn asymptotic_beta_derivatives_hold_against_mpmath_from_shape_three() {
    let (mut worst, mut worst_exact): (f64, f64) = (0.0, 0.0);
    for [a, b, z, da, db] in MPMATH_REPARAM {
        assert!(a.min(b) >= MIN_ASYMPTOTIC_SHAPE);
        let approx = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
        let exact = quadrature_reparam(a, b, z);
        let bound = 0.08 / (a.min(b) * a.min(b));
        for (i, reference) in [da, db].into_iter().enumerate() {
            worst = worst.max((approx[i] - reference).abs() / reference.abs() / bound);
            worst_exact = worst_exact.max((exact[i] - reference).abs() / reference.abs());
        }
    }
    assert!(worst < 1.0, "worst error {worst} times the bound");
    assert!(
        worst_exact < 1e-6,
        "the quadrature's worst error {worst_exact:e}"
    );
}

/// Stirling's `ln B(α, β)` (the asymptotic path's `log q`) agrees with statrs' `ln_beta` to
/// rounding from shape 8 on, even and skewed shapes up to 1e6.
#[test]
fn stirling_ln_beta_agrees_with_statrs() {
    use rand::RngExt;
    let mut rng = stream_rng(8, 8);
    let span = (1e6f64 / 8.0).ln();
    let mut worst: f64 = 0.0;
    for i in 0..20000 {
        let (a, b) = if i == 0 {
            (8.0, 8.0)
        } else {
            (
                8.0 * (rng.random::<f64>() * span).exp(),
                8.0 * (rng.random::<f64>() * span).exp(),
            )
        };
        let exact = statrs::function::beta::ln_beta(a, b);
        let fast = crate::guide::ln_beta_stirling(a, b);
        // Both lose about 1e-16 of the largest term, (α + β) ln(α + β).
        let scale = (a + b) * (a + b).ln();
        worst = worst.max((fast - exact).abs() / scale);
    }
    assert!(
        worst < 1e-14,
        "worst difference {worst:e} of (α + β) ln(α + β)"
    );
}

/// The digammas of the Stirling path, from the logarithms it shares, are statrs' to the bit: from
/// 12 (where statrs takes no recurrence step) to 1e9, and statrs' own below 12.
#[test]
fn digamma_from_shared_ln_is_statrs_to_the_bit() {
    let mut x = 1.0;
    let mut from_twelve = 0;
    while x < 1e9 {
        let want = statrs::function::gamma::digamma(x);
        let got = crate::guide::digamma_from_ln(x, x.ln());
        assert_eq!(got.to_bits(), want.to_bits(), "{x}");
        from_twelve += usize::from(x >= 12.0);
        x *= 1.0 + 1e-4;
    }
    assert!(from_twelve > 100_000, "{from_twelve}");
    // A wrong logarithm shows from 12 on (the shortcut is taken) and not below (it is not).
    assert_ne!(
        crate::guide::digamma_from_ln(12.0, 2.5),
        statrs::function::gamma::digamma(12.0)
    );
    assert_eq!(
        crate::guide::digamma_from_ln(11.9, 0.0).to_bits(),
        statrs::function::gamma::digamma(11.9).to_bits()
    );
}

/// The same bound over random shapes (log-uniform in 50-1e5 each) and samples drawn from the
/// Beta itself, 20000 draws; past the bound's reach (huge shapes) the quadrature's own error,
/// about 1e-10 relative, is the floor.
#[test]
fn asymptotic_beta_derivatives_hold_over_random_shapes_and_draws() {
    use rand::RngExt;
    let mut rng = stream_rng(5, 5);
    let span = (1e5f64 / ASYMPTOTIC_MIN_SHAPE).ln();
    for _ in 0..20000 {
        let a = (rng.random::<f64>() * span).exp() * ASYMPTOTIC_MIN_SHAPE;
        let b = (rng.random::<f64>() * span).exp() * ASYMPTOTIC_MIN_SHAPE;
        let dist = rand_distr::Beta::new(a, b).unwrap();
        let z: f64 = rand_distr::Distribution::sample(&dist, &mut rng);
        let z = z.clamp(1e-12, 1.0 - 1e-12);
        let exact = quadrature_reparam(a, b, z);
        let approx = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
        let bound = (0.05 / (a.min(b) * a.min(b))).max(1e-9);
        for i in 0..2 {
            let rel = (approx[i] - exact[i]).abs() / exact[i].abs();
            assert!(rel < bound, "({a}, {b}) at {z}: {rel:e} against {bound:e}");
        }
    }
}
