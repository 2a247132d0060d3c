//! appraise-experiments (work in progress).
