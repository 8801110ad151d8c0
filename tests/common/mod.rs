//! Helpers shared by the integration tests.
pub mod walk_fixture;
