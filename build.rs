//! Links the embedded interpreter and libtorch so the binary finds the right libraries by
//! itself: an `RPATH` (not `RUNPATH`, so even `LD_LIBRARY_PATH` cannot swap in Debian's own
//! libpython) to the interpreter's `LIBDIR` and to the torch wheel's `lib/`.
//!
//! It does not link `libtorch_cuda` (the CUDA wheel's backend, pip's default on Linux): nothing
//! in our code or tch's calls into it by symbol, so `--as-needed` drops it, and the binary
//! loads it at run time only where a device may be a GPU (`engine::torch::load_cuda`, with
//! `dlopen` through this `RPATH`), so that `legible --help`, `report` or `scene check` do not
//! map 370 MB of CUDA libraries (tch-rs issues #329, #907 are what linking it took instead).
//!
//! The Python environment comes from `PYO3_PYTHON` (set by the Makefile from
//! `python/setup_env.sh`, which the binary also asks at run time).
use std::process::Command;

const QUERY: &str = r#"
import importlib.util, os, sysconfig
print(sysconfig.get_config_var("LIBDIR"))
spec = importlib.util.find_spec("torch")
print(os.path.join(spec.submodule_search_locations[0], "lib") if spec else "")
"#;

fn main() {
    println!("cargo:rerun-if-env-changed=PYO3_PYTHON");
    println!("cargo:rerun-if-changed=python/requirements.txt");
    let python = std::env::var("PYO3_PYTHON").unwrap_or_else(|_| {
        panic!(
            "PYO3_PYTHON is not set: build with `make build` (or `make test`), which creates \
             the Python environment first and points cargo at it"
        )
    });
    let output = Command::new(&python)
        .args(["-c", QUERY])
        .output()
        .unwrap_or_else(|error| panic!("cannot run PYO3_PYTHON={python}: {error}"));
    assert!(
        output.status.success(),
        "PYO3_PYTHON={python} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8(output.stdout).expect("interpreter printed UTF-8 paths");
    let mut lines = stdout.lines();
    let libpython_dir = lines.next().unwrap_or_default();
    let torch_lib_dir = lines.next().unwrap_or_default();
    assert!(
        !torch_lib_dir.is_empty(),
        "PYO3_PYTHON={python} has no torch: install python/requirements.txt into it"
    );
    println!("cargo:rustc-link-arg=-Wl,--disable-new-dtags");
    for dir in [libpython_dir, torch_lib_dir] {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
