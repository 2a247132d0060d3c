//! appraise-affect (work in progress).
