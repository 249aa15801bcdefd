//! Which process of which host wrote a run: how a writer tells that a run left `running`
//! belongs to a process that has ended (Linux `/proc`).

/// This host's name, where the system tells it.
pub(crate) fn host() -> Option<String> {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
}

/// Whether a process of this host exists (Linux `/proc`; elsewhere assumed alive).
pub(crate) fn process_alive(pid: i64) -> bool {
    if !std::path::Path::new("/proc/self").exists() {
        return true;
    }
    std::path::Path::new(&format!("/proc/{pid}")).exists()
}
