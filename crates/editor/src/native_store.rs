//! The native app's saved session: one file in the platform's data directory
//! (`$XDG_DATA_HOME/cactus/session.bin`, else `~/.local/share/cactus/session.bin`;
//! `%APPDATA%\cactus` on Windows; `~/Library/Application Support/cactus` on macOS),
//! written on a background thread to a temporary file that then replaces the old one,
//! so a crash mid-write leaves the previous session.

use std::path::PathBuf;

use crate::session_restore::SessionStore;

/// The session file; see the module docs.
pub struct FileStore {
    path: PathBuf,
}

impl FileStore {
    /// The store at `path`.
    pub fn at(path: PathBuf) -> Self {
        Self { path }
    }

    /// The store in the platform's data directory, if one can be found.
    pub fn in_data_dir() -> Option<Self> {
        let var = |k: &str| {
            std::env::var_os(k)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from)
        };
        let base = if cfg!(windows) {
            var("APPDATA")?
        } else if cfg!(target_os = "macos") {
            var("HOME")?.join("Library").join("Application Support")
        } else {
            var("XDG_DATA_HOME").or_else(|| var("HOME").map(|h| h.join(".local").join("share")))?
        };
        Some(Self::at(base.join("cactus").join("session.bin")))
    }
}

impl SessionStore for FileStore {
    fn load(&self) -> Option<Result<Vec<u8>, String>> {
        match std::fs::read(&self.path) {
            Ok(bytes) => Some(Ok(bytes)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => Some(Err(format!("{}: {e}", self.path.display()))),
        }
    }

    fn save(&self, bytes: Vec<u8>) {
        let path = self.path.clone();
        std::thread::spawn(move || {
            let tmp = path.with_extension("bin.tmp");
            let result = path
                .parent()
                .map_or(Ok(()), std::fs::create_dir_all)
                .and_then(|()| std::fs::write(&tmp, &bytes))
                .and_then(|()| std::fs::rename(&tmp, &path));
            if let Err(e) = result {
                log::warn!("could not save the session to {}: {e}", path.display());
            }
        });
    }

    fn clear(&self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_file_loads_back_and_clear_removes_it() {
        let dir = std::env::temp_dir().join(format!("cactus-store-{}", std::process::id()));
        let store = FileStore::at(dir.join("sub").join("session.bin"));
        assert!(store.load().is_none(), "nothing yet");
        store.save(b"abc".to_vec());
        // The write happens on a thread.
        let mut loaded = None;
        for _ in 0..200 {
            if let Some(Ok(bytes)) = store.load() {
                loaded = Some(bytes);
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        assert_eq!(loaded.as_deref(), Some(b"abc".as_slice()));
        store.clear();
        assert!(store.load().is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
