//! appraise-idiom (work in progress).
