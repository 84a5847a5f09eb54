//! The shared harness of the two call-sequence fuzzers (`fuzz_targets/call_sequence.rs`, FMI 2.0,
//! and `fuzz_targets/call_sequence3.rs`, FMI 3.0). What both standards have in common is written
//! here once; each target keeps only its own function signatures and names, its state machines
//! (the oracle of which function is allowed in which state) and its own checks:
//! - [`fmu`]: every item of the FMU's crate the fuzzers use (one place to change when it moves);
//! - [`input`]: the byte-stream decoder (numbers, value references, strings, array pointers)
//!   and the run loop of one input;
//! - [`oracle`]: the expected state of an instance (snapshots, FMU-state bytes, statuses) and
//!   the checks every call of either standard gets;
//! - [`slots`]: the two instance slots, their live FMU-state handles and the stored blobs;
//! - [`fmu_state`]: the six FMU-state functions (get, set, free, size, serialize, deserialize)
//!   and their checks, over a [`fmu_state::StateAbi`] each target implements.

pub mod fmu;
pub mod fmu_state;
pub mod input;
pub mod oracle;
pub mod slots;
