//! No code. Its manifest asks for the union of the features the workspace's
//! crates, tests and front ends ask of their shared dependencies, so that
//! each build selects the same features and reuses the others' artifacts.
#![no_std]
