//! Token soup: every input byte picks a token of the language, so that the fuzzer builds
//! near-programs and reaches deep grammar paths (nested blocks, switch arms, bindings,
//! interpolations) that random bytes rarely do. Then the same checks as `parse_check`.
//!
//! See `arbor_fuzz::token_soup` for how bytes become tokens.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    arbor_fuzz::exercise(&arbor_fuzz::token_soup(data));
});
