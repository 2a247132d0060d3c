//! appraise-example-corridor (work in progress).
