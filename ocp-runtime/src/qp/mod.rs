//! QP backends.
