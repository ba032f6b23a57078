//! Binding numbers, limits and method ids shared with the shaders, generated
//! by `build.rs` from `shaders/layout.txt` (the one source of them).

include!(concat!(env!("OUT_DIR"), "/layout.rs"));
