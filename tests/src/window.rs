//! What the window tests share: an X server of their own (Xvfb, which
//! ci/setup installs) and the checks of a windowed program's output.

use std::process::{Child, Command, Output, Stdio};

/// An Xvfb server on a display it picked itself (`-displayfd`), killed when
/// dropped.
pub struct XServer {
    child: Child,
    /// `:N`, for DISPLAY.
    pub display: String,
}

impl XServer {
    /// Starts one; panics with how to install Xvfb when it is missing.
    pub fn start() -> XServer {
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1024x768x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb is not installed: apt-get install xvfb (ci/setup installs it)");
        let mut line = String::new();
        let mut reader = std::io::BufReader::new(child.stdout.take().unwrap());
        std::io::BufRead::read_line(&mut reader, &mut line).unwrap();
        let n: u32 = line
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("Xvfb did not start (it printed '{line}')"));
        XServer {
            child,
            display: format!(":{n}"),
        }
    }

    /// `program`, to be run on this display.
    pub fn command(&self, program: &str) -> Command {
        let mut cmd = Command::new(program);
        cmd.env("DISPLAY", &self.display);
        cmd
    }
}

impl Drop for XServer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The program's stdout, after checking it exited 0 and printed no
/// validation message, error or warning on stderr.
pub fn check_clean(out: &Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
    for bad in ["VUID", "Validation", "SYNC-HAZARD", "ERROR", "WARN"] {
        assert!(!stderr.contains(bad), "{what} printed '{bad}':\n{stderr}");
    }
    stdout
}

/// The numbers of the run's `window: ...` summary line: frames, swapchain
/// recreations, resizes, final size and present mode.
pub fn summary(stdout: &str) -> (u64, u64, u64, (u32, u32), String) {
    let line = stdout
        .lines()
        .find(|l| l.starts_with("window: "))
        .unwrap_or_else(|| panic!("no summary line in:\n{stdout}"));
    let words: Vec<&str> = line.split([' ', ',']).filter(|w| !w.is_empty()).collect();
    let num = |after: &str| -> u64 {
        let i = words.iter().position(|w| *w == after).unwrap();
        words[i - 1].parse().unwrap()
    };
    let size = words[words.iter().position(|w| *w == "final").unwrap() + 1];
    let (w, h) = size.split_once('x').unwrap();
    let mode = words[words.iter().position(|w| *w == "final").unwrap() + 2].to_string();
    (
        num("frames"),
        num("swapchain"),
        num("resizes"),
        (w.parse().unwrap(), h.parse().unwrap()),
        mode,
    )
}
