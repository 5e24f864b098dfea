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

/// A windowed program run with its stderr read line by line as it comes:
/// what the `--watch` tests drive (edit a file, wait for the line that
/// says the program saw it, close the window with Esc).
pub struct Watching<'x> {
    x: &'x XServer,
    child: Child,
    lines: std::sync::mpsc::Receiver<String>,
    reader: std::thread::JoinHandle<String>,
}

impl<'x> Watching<'x> {
    /// Starts `cmd` (made with [`XServer::command`]) with stdout and stderr
    /// piped.
    pub fn start(x: &'x XServer, mut cmd: Command) -> Watching<'x> {
        use std::io::BufRead;
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr = child.stderr.take().unwrap();
        let (tx, lines) = std::sync::mpsc::channel::<String>();
        let reader = std::thread::spawn(move || {
            let mut all = String::new();
            for line in std::io::BufReader::new(stderr)
                .lines()
                .map_while(Result::ok)
            {
                all.push_str(&line);
                all.push('\n');
                let _ = tx.send(line);
            }
            all
        });
        Watching {
            x,
            child,
            lines,
            reader,
        }
    }

    /// Waits (60 s at most) for a stderr line containing `what`, and
    /// returns it.
    pub fn wait_for(&self, what: &str) -> String {
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) if line.contains(what) => return line,
                Ok(_) => {}
                Err(_) => panic!("no line with '{what}' within 60 s"),
            }
        }
    }

    /// Presses Esc in the window whose title contains `title`, waits for
    /// the program to end and returns its whole output (stderr: every
    /// line).
    pub fn close(mut self, title: &str) -> Output {
        let xdotool = |a: &[&str]| {
            let s =
                self.x.command("xdotool").args(a).output().expect(
                    "xdotool is not installed: apt-get install xdotool (ci/setup installs it)",
                );
            String::from_utf8_lossy(&s.stdout).trim().to_string()
        };
        let id = xdotool(&["search", "--sync", "--name", title]);
        let id = id.lines().next().unwrap_or_default().to_string();
        xdotool(&["windowfocus", "--sync", &id]);
        xdotool(&["key", "Escape"]);
        let status = self.child.wait().unwrap();
        let mut stdout = Vec::new();
        if let Some(mut out) = self.child.stdout.take() {
            std::io::Read::read_to_end(&mut out, &mut stdout).unwrap();
        }
        let stderr = self.reader.join().unwrap();
        Output {
            status,
            stdout,
            stderr: stderr.into_bytes(),
        }
    }
}
