use super::*;

#[test]
fn validate_names_the_bad_field() {
    assert!(ResponseConfig::paper().validate().is_ok());
    let cases: Vec<(&str, ResponseConfig)> = vec![
        (
            "p_z_p_lim",
            ResponseConfig {
                p_z_p_lim: -0.1,
                ..ResponseConfig::paper()
            },
        ),
        (
            "p_z_i_lim",
            ResponseConfig {
                p_z_i_lim: 1.0,
                ..ResponseConfig::paper()
            },
        ),
        (
            "p_z_i_delta",
            ResponseConfig {
                p_z_i_delta: f64::NAN,
                ..ResponseConfig::paper()
            },
        ),
        (
            "p_z_c_lim",
            ResponseConfig {
                p_z_c_lim: 2.0,
                ..ResponseConfig::paper()
            },
        ),
        (
            "p_min_backtracking",
            ResponseConfig {
                p_min_backtracking: -1.0,
                ..ResponseConfig::paper()
            },
        ),
        (
            "max_backtracking_evaluations",
            ResponseConfig {
                max_backtracking_evaluations: 0,
                ..ResponseConfig::paper()
            },
        ),
    ];
    for (field, c) in cases {
        let err = c.validate().unwrap_err();
        assert_eq!(err.field, field);
        assert!(err.to_string().contains(field));
        assert!(AffectiveController::<2>::new(c).is_err());
    }
}

#[test]
fn unknown_fields_are_rejected() {
    let json = serde_json::to_string(&ResponseConfig::paper()).unwrap();
    let back: ResponseConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, ResponseConfig::paper());
    let bad = json.replace("p_z_p_lim", "p_z_p_limit");
    let err = serde_json::from_str::<ResponseConfig>(&bad).unwrap_err();
    assert!(err.to_string().contains("p_z_p_limit"), "{err}");
}
