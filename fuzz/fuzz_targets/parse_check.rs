//! Any bytes: decode them as a `.tree` file (invalid UTF-8 is replaced), parse, check and,
//! when the checker finds no error, format to a fixed point. Nothing may panic or hang.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (text, _bad_utf8) = lang::scan::decode(lang::FileId(0), data);
    arbor_fuzz::exercise(&text);
});
