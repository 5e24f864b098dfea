//! What the window tests share: an X server of their own.

use std::process::{Child, Command, Stdio};

/// An Xvfb server on a display it picked itself (`-displayfd`), killed when
/// dropped.
pub struct XServer {
    child: Child,
    /// `:N`, for DISPLAY.
    pub display: String,
}

impl XServer {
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
    #[allow(dead_code)]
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
