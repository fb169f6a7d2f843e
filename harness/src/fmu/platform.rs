//! The FMI 2.0 platforms: where an FMU keeps the binary for each operating
//! system and processor (`binaries/<folder>/<modelIdentifier>.<extension>`,
//! FMI 2.0 section 2.2.1), and the one this build of the harness loads.

use std::fmt;

/// An FMI 2.0 platform of 64-bit x86 binaries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Platform {
    /// Linux, `.so`.
    Linux64,
    /// Windows, `.dll`.
    Win64,
    /// macOS, `.dylib`.
    Darwin64,
}

impl Platform {
    /// Every platform the standard names for 64-bit x86.
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Darwin64];

    /// The folder under `binaries/`.
    pub const fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    /// The shared library's file extension, without the dot.
    pub const fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    /// The platform of a `binaries/` folder name.
    pub fn from_folder(folder: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.folder() == folder)
    }

    /// `binaries/<folder>/<model_identifier>.<extension>`, as an archive
    /// entry name (with `/`).
    pub fn binary_entry(self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{model_identifier}.{}",
            self.folder(),
            self.extension()
        )
    }

    /// The folder under `binaries/` in an FMI 3.0 FMU (its platform tuple).
    pub const fn fmi3_folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "x86_64-linux",
            Platform::Win64 => "x86_64-windows",
            Platform::Darwin64 => "x86_64-darwin",
        }
    }

    /// The path of the binary of `model_identifier` in an FMI 3.0 FMU.
    pub fn fmi3_binary_entry(self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{model_identifier}.{}",
            self.fmi3_folder(),
            self.extension()
        )
    }
}

impl fmt::Display for Platform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.folder())
    }
}

/// The platform whose binaries this build of the harness loads: the one it
/// is compiled for.
#[cfg(all(target_arch = "x86_64", target_os = "linux"))]
pub const HOST: Platform = Platform::Linux64;
#[cfg(all(target_arch = "x86_64", target_os = "windows"))]
pub const HOST: Platform = Platform::Win64;
#[cfg(all(target_arch = "x86_64", target_os = "macos"))]
pub const HOST: Platform = Platform::Darwin64;
#[cfg(not(all(
    target_arch = "x86_64",
    any(target_os = "linux", target_os = "windows", target_os = "macos")
)))]
compile_error!(
    "the harness imports FMI 2.0 binaries of linux64, win64 or darwin64 (x86_64) only: \
     FMI 2.0 names no platform folder for this target"
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_name_their_platform_and_back() {
        for p in Platform::ALL {
            assert_eq!(Platform::from_folder(p.folder()), Some(p));
        }
        assert_eq!(Platform::from_folder("aarch64-linux"), None);
        assert_eq!(
            Platform::Win64.binary_entry("ArxPlant"),
            "binaries/win64/ArxPlant.dll"
        );
        assert_eq!(
            Platform::Linux64.binary_entry("ArxPlant"),
            "binaries/linux64/ArxPlant.so"
        );
    }
}
