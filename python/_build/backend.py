"""The build backend: maturin's, after a check that a Rust toolchain is
there. Without `cargo` on PATH maturin would download a whole toolchain
(about 1 GB, silently, behind pip's "still running…"); this fails at once
and says what to do instead. Rust ≥ 1.89 (Cargo.toml's rust-version)."""

import os
import re
import shutil
import subprocess

# maturin reads it when it lists its build requirements and when it builds;
# set empty, it lets maturin fetch a toolchain as before.
_FETCH = os.environ.get("MATURIN_NO_INSTALL_RUST") == ""
os.environ.setdefault("MATURIN_NO_INSTALL_RUST", "1")

import maturin  # noqa: E402

MINIMUM = (1, 89)


def _require_rust():
    cargo = shutil.which("cargo")
    if cargo is None and _FETCH:
        return
    if cargo is None:
        raise SystemExit(
            "gearsweep: building from source needs Rust >= 1.89 with cargo on PATH "
            "(https://rustup.rs: `curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh`), "
            "or install a wheel built elsewhere with `maturin build --release` (python/README.md, "
            "\"Install\"). Set MATURIN_NO_INSTALL_RUST= (empty) to let maturin fetch a toolchain itself."
        )
    version = subprocess.run([cargo, "--version"], capture_output=True, text=True).stdout
    found = re.search(r"(\d+)\.(\d+)", version)
    if found and tuple(int(v) for v in found.groups()) < MINIMUM:
        raise SystemExit(f"gearsweep: building from source needs Rust >= 1.89; found {version.strip()} "
                         "(`rustup update`)")


def get_requires_for_build_wheel(config_settings=None):
    return maturin.get_requires_for_build_wheel(config_settings)


def get_requires_for_build_sdist(config_settings=None):
    return maturin.get_requires_for_build_sdist(config_settings)


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    _require_rust()
    return maturin.prepare_metadata_for_build_wheel(metadata_directory, config_settings)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    _require_rust()
    return maturin.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    _require_rust()
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)


def build_sdist(sdist_directory, config_settings=None):
    return maturin.build_sdist(sdist_directory, config_settings)


def get_requires_for_build_editable(config_settings=None):
    return maturin.get_requires_for_build_editable(config_settings)


prepare_metadata_for_build_editable = prepare_metadata_for_build_wheel
