//! Token soup (see `arbor_fuzz::token_soup`) that checks clean is compiled and ticked with
//! the trace on: compile, tick, halt and trace formatting never panic or hang.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    arbor_fuzz::run(&arbor_fuzz::token_soup(data));
});
