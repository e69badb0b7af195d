//! Files a run writes: the streaming trace (CSV) and the summary (JSON, written atomically).

use anyhow::{Context, Result};
use nhsim_sim::run::columns::TraceColumn;
use nhsim_sim::run::{Frame, Observer};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::JoinHandle;

/// Streams `t,theta1,…,theta{n−1},phi,u1,u2[,plant columns…]` rows (s, rad, rad/s, then the
/// plant's own units) to a CSV file as the run goes, at most one row per `interval_s` of
/// simulated time (0: every step; the first and last frames are always written). Numbers are
/// written in their shortest round-trip form ([`write_number`]: `1e-7`, not `0.0000001`): the
/// same value as the standard library's formatting, at about a sixth of its cost.
///
/// The run's thread only copies each row's numbers into a chunk. Where the process may use
/// more than one core, a thread of the writer's own formats the chunks and writes them, so that
/// the trace's text and its system calls (a sixth of a 1 kHz rig run's time) leave the
/// simulation's thread; on one core the run's thread writes each chunk itself, since a second
/// thread would only take turns with it. The chunks in flight are bounded, so a writer slower
/// than the run holds the run back rather than filling memory. A write error stops the run at
/// its next chunk, or fails [`TraceWriter::finish`] at the end; `finish` returns an error the
/// run was stopped with again, so that either way the trace's error is the one reported.
pub struct TraceWriter {
    sink: Sink,
    /// The error that stopped the trace, as the run was told it: `finish` returns it again.
    failed: Option<String>,
    rows: Vec<f64>,
    width: usize,
    header_done: bool,
    path: PathBuf,
    extra: Vec<TraceColumn>,
    interval_s: f64,
    next_t: f64,
    /// An earlier run's trace at this path, being removed.
    _earlier: Discard,
}

/// An earlier run's file at a path about to be written, set aside and removed on a thread of
/// its own, so that the run does not wait for it.
///
/// A trace is written as a new file, not over the old one truncated: ext4 (this kind of
/// machine's filesystem) writes a file truncated and then written back as soon as it is closed,
/// on the closing thread, and a new file's pages go back in the background. Removing the old
/// file frees its blocks, which waits on the disk: 2–7 ms for the rig's 5.9 MB trace on this
/// machine, 0.5 ms of it CPU, and up to 2 ms for a 5 kB summary. The removal is waited for when
/// the `Discard` is dropped.
#[derive(Default)]
pub struct Discard(Option<JoinHandle<()>>);

impl Discard {
    /// Sets `path` aside if it is a regular file (anything else is left as it is) and removes
    /// it in the background, or at once where it cannot be set aside; the error is that
    /// removal's.
    pub fn earlier(path: &Path) -> std::io::Result<Self> {
        if !std::fs::symlink_metadata(path).is_ok_and(|m| m.is_file()) {
            return Ok(Self(None));
        }
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
        let aside = path.with_file_name(format!(".{name}.old{}", std::process::id()));
        if std::fs::rename(path, &aside).is_err() {
            return std::fs::remove_file(path).map(|()| Self(None));
        }
        let remove = aside.clone();
        let removal = std::thread::Builder::new()
            .name("earlier output".into())
            .spawn(move || {
                std::fs::remove_file(remove).ok();
            });
        match removal {
            Ok(h) => Ok(Self(Some(h))),
            Err(_) => std::fs::remove_file(aside).map(|()| Self(None)),
        }
    }
}

impl Drop for Discard {
    fn drop(&mut self) {
        if let Some(h) = self.0.take() {
            let _ = h.join();
        }
    }
}

/// Where the chunks go.
enum Sink {
    /// To the writer thread, whose buffers come back for reuse.
    Thread {
        to_writer: Option<SyncSender<Chunk>>,
        recycled: Receiver<Vec<f64>>,
        writer: Option<JoinHandle<std::io::Result<()>>>,
    },
    /// Written on the run's thread.
    Inline(Option<CsvRows>),
}

/// What a chunk holds: the header line with the numbers in a row, or rows.
enum Chunk {
    Header(String, usize),
    Rows(Vec<f64>),
}

/// Numbers in a chunk of rows (64 KB; 481 rows of a rig's 17 columns).
const CHUNK_NUMBERS: usize = 8192;
/// Chunks on their way to the writer thread at most.
const CHUNKS_IN_FLIGHT: usize = 4;

/// The CSV text of the chunks, buffered to the file.
struct CsvRows {
    out: BufWriter<File>,
    buf: zmij::Buffer,
    width: usize,
}

impl CsvRows {
    fn write(&mut self, chunk: &Chunk) -> std::io::Result<()> {
        match chunk {
            Chunk::Header(line, n) => {
                self.width = (*n).max(1);
                self.out.write_all(line.as_bytes())
            }
            Chunk::Rows(rows) => self.write_rows(rows),
        }
    }

    fn write_rows(&mut self, rows: &[f64]) -> std::io::Result<()> {
        let w = &mut self.out;
        for row in rows.chunks(self.width) {
            for (i, &x) in row.iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                write_number(w, &mut self.buf, x)?;
            }
            w.write_all(b"\n")?;
        }
        Ok(())
    }
}

impl TraceWriter {
    /// Creates `path` anew (an earlier file there set aside: [`Discard`]), and starts its writer
    /// thread where more than one core is available.
    pub fn create(path: &Path, interval_s: f64) -> Result<Self> {
        Self::create_with(path, interval_s, 1)
    }

    /// [`Self::create`] for one of `runs` runs going on at once (a sweep's jobs): the writer
    /// takes a thread of its own only where the process may use more cores than that.
    pub fn create_with(path: &Path, interval_s: f64, runs: usize) -> Result<Self> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Self::create_on(path, interval_s, cores > runs)
    }

    /// [`Self::create`] with the writer on a thread of its own or on the run's.
    fn create_on(path: &Path, interval_s: f64, threaded: bool) -> Result<Self> {
        // A symlinked trace is written through, as before.
        let earlier = Discard::earlier(path).unwrap_or_default();
        let f = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let mut csv = CsvRows {
            // 1 MB a write call: a 20 s rig's 5.9 MB trace in six calls instead of ninety.
            out: BufWriter::with_capacity(1 << 20, f),
            buf: zmij::Buffer::new(),
            width: 1,
        };
        let sink = if threaded {
            let (to_writer, from_run) = std::sync::mpsc::sync_channel::<Chunk>(CHUNKS_IN_FLIGHT);
            let (recycle, recycled) = std::sync::mpsc::channel();
            let writer = std::thread::Builder::new()
                .name("trace writer".into())
                .spawn(move || {
                    for chunk in from_run {
                        csv.write(&chunk)?;
                        if let Chunk::Rows(mut rows) = chunk {
                            rows.clear();
                            // The run may have finished and stopped taking buffers back.
                            let _ = recycle.send(rows);
                        }
                    }
                    csv.out.flush()
                })
                .context("cannot start the trace's writer thread")?;
            Sink::Thread {
                to_writer: Some(to_writer),
                recycled,
                writer: Some(writer),
            }
        } else {
            Sink::Inline(Some(csv))
        };
        Ok(Self {
            sink,
            failed: None,
            rows: Vec::with_capacity(CHUNK_NUMBERS),
            width: 0,
            header_done: false,
            path: path.to_path_buf(),
            extra: Vec::new(),
            interval_s,
            next_t: f64::NEG_INFINITY,
            _earlier: earlier,
        })
    }

    /// Writes every row and closes the file. A trace that holds no row (a run that failed in
    /// its first step) is removed rather than left as an empty file.
    pub fn finish(mut self) -> Result<()> {
        let sent = self.send_rows();
        let written = self.close();
        if let Some(e) = self.failed.take() {
            // The rows before the error are written as far as they can be.
            return Err(anyhow::anyhow!("{e}"));
        }
        written
            .and(sent)
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        if !self.header_done {
            std::fs::remove_file(&self.path)
                .with_context(|| format!("cannot remove the empty {}", self.path.display()))?;
        }
        Ok(())
    }

    /// Hands the rows gathered so far on.
    fn send_rows(&mut self) -> std::io::Result<()> {
        if self.rows.is_empty() {
            return Ok(());
        }
        match &mut self.sink {
            Sink::Inline(Some(csv)) => {
                let written = csv.write_rows(&self.rows);
                self.rows.clear();
                written
            }
            Sink::Thread { recycled, .. } => {
                let next = recycled
                    .try_recv()
                    .unwrap_or_else(|_| Vec::with_capacity(CHUNK_NUMBERS));
                let rows = std::mem::replace(&mut self.rows, next);
                self.send(Chunk::Rows(rows))
            }
            Sink::Inline(None) => Err(closed()),
        }
    }

    /// Writes a chunk, or hands it to the writer thread. A writer that has stopped (on a
    /// write error) has dropped its end; its error is the one [`Self::close`] returns.
    fn send(&mut self, chunk: Chunk) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Thread {
                to_writer: Some(tx),
                ..
            } => tx.send(chunk).map_err(|_| closed()),
            Sink::Inline(Some(csv)) => csv.write(&chunk),
            _ => Err(closed()),
        }
    }

    /// Closes the channel and waits for the writer (or flushes the file): the result.
    fn close(&mut self) -> std::io::Result<()> {
        match &mut self.sink {
            Sink::Thread {
                to_writer, writer, ..
            } => {
                *to_writer = None;
                match writer.take().map(JoinHandle::join) {
                    Some(Ok(written)) => written,
                    Some(Err(_)) => Err(std::io::Error::other("the trace's writer panicked")),
                    None => Ok(()),
                }
            }
            Sink::Inline(csv) => csv.take().map_or(Ok(()), |mut c| c.out.flush()),
        }
    }

    /// The error that stopped the trace, as the run reports it (and `finish` again).
    fn failure(&mut self, e: std::io::Error) -> String {
        let e = self.close().err().unwrap_or(e);
        let message = format!("writing {}: {e}", self.path.display());
        self.failed = Some(message.clone());
        message
    }
}

/// The error of a trace whose writer has stopped or been closed.
fn closed() -> std::io::Error {
    std::io::Error::other("the trace's writer has stopped")
}

impl Drop for TraceWriter {
    /// Rows gathered before an early return are still written, as a buffered file's would be.
    fn drop(&mut self) {
        let _ = self.send_rows();
        let _ = self.close();
    }
}

impl Observer for TraceWriter {
    fn start(&mut self, extra: &[TraceColumn]) -> Result<(), String> {
        self.extra = extra.to_vec();
        Ok(())
    }

    fn observe(&mut self, f: &Frame) -> Result<(), String> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        if f.t < self.next_t - 1e-12 && !f.last {
            return Ok(());
        }
        self.next_t = f.t + self.interval_s;
        if !self.header_done {
            let mut line = String::from("t");
            for i in 1..=f.y.joints() {
                line += &format!(",theta{i}");
            }
            line += ",phi,u1,u2";
            if f.clock.is_some() {
                line += ",clock_s";
            }
            for c in &self.extra {
                line += &format!(",{}", c.name);
            }
            line.push('\n');
            self.width = 1 + f.y.joints() + 3 + usize::from(f.clock.is_some()) + self.extra.len();
            if let Err(e) = self.send(Chunk::Header(line, self.width)) {
                return Err(self.failure(e));
            }
            self.header_done = true;
        }
        let before = self.rows.len();
        self.rows.push(f.t);
        self.rows.extend_from_slice(f.y.theta());
        self.rows.extend_from_slice(&[f.y.phi, f.u.u1, f.u.u2]);
        self.rows.extend(f.clock);
        self.rows.extend_from_slice(f.extra);
        if self.rows.len() - before != self.width {
            let got = self.rows.len() - before;
            self.rows.truncate(before);
            let message = format!(
                "writing {}: a row of {got} numbers under a header of {}",
                self.path.display(),
                self.width
            );
            self.failed = Some(message.clone());
            return Err(message);
        }
        if self.rows.len() + self.width > CHUNK_NUMBERS {
            if let Err(e) = self.send_rows() {
                return Err(self.failure(e));
            }
        }
        Ok(())
    }
}

/// Writes `x` in its shortest round-trip form, `ryu`'s text (`1e-7`, `1e16`, `-0.0`, `NaN`):
/// `zmij` (Schubfach with a table of exponent strings, about twice `ryu`'s speed) gives the same
/// digits and notation except for a positive exponent's sign (`1e+16`), which is dropped.
pub fn write_number(w: &mut impl Write, buf: &mut zmij::Buffer, x: f64) -> std::io::Result<()> {
    let s = buf.format(x);
    // Only |x| ≥ 1e16 is written with a positive exponent.
    if x.abs() >= 1e16 {
        if let Some(i) = s.find("e+") {
            w.write_all(&s.as_bytes()[..=i])?;
            return w.write_all(&s.as_bytes()[i + 2..]);
        }
    }
    w.write_all(s.as_bytes())
}

/// Writes `contents` to `path` atomically: a temporary file in the same directory, then rename,
/// so a reader never sees a half-written file, nor one that an interrupted process left.
///
/// Not synced to the disk: a run's summary, like the trace beside it, which never was (an
/// fsync waited 1.5–4 ms a run on this kind of machine). After a power loss either may be
/// empty or missing, as may any file the kernel had not yet written back.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    write_replacing(path, contents, false)
}

/// [`write_atomic`], synced to the disk before the rename: for what other files' presence
/// vouches for (a sweep's case summary, which its `case.json`, written after it, declares
/// finished; its manifest, which `--resume` must read), so that the order on the disk is the
/// order written, whatever a power loss leaves.
pub fn write_durable(path: &Path, contents: &[u8]) -> Result<()> {
    write_replacing(path, contents, true)
}

fn write_replacing(path: &Path, contents: &[u8], sync: bool) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("out"),
        std::process::id()
    ));
    {
        let mut f =
            File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        f.write_all(contents)?;
        if sync {
            f.sync_all()?;
        }
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        std::fs::remove_file(&tmp).ok();
        anyhow::Error::new(e).context(format!("cannot write {}", path.display()))
    })
}

/// Turns Ctrl-C (SIGINT), SIGTERM and SIGHUP into a clean stop: the run loop's next frame ends the run, and the caller
/// flushes the trace and the recording before exiting.
pub struct Interrupt {
    flag: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl Interrupt {
    /// Installs the handler (once per process; later calls share the flag).
    pub fn install() -> Self {
        use std::sync::atomic::AtomicBool;
        use std::sync::{Arc, OnceLock};
        static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
        let flag = FLAG
            .get_or_init(|| {
                let f = Arc::new(AtomicBool::new(false));
                let g = f.clone();
                // If a handler cannot be installed the run simply is not interruptible cleanly.
                let _ =
                    ctrlc::set_handler(move || g.store(true, std::sync::atomic::Ordering::SeqCst));
                f
            })
            .clone();
        Self { flag }
    }

    /// Whether the process was asked to stop.
    pub fn fired(&self) -> bool {
        self.flag.load(std::sync::atomic::Ordering::SeqCst)
    }
}

impl Observer for Interrupt {
    fn observe(&mut self, _f: &Frame) -> Result<(), String> {
        if self.fired() {
            Err("interrupted (Ctrl-C, SIGTERM or SIGHUP)".into())
        } else {
            Ok(())
        }
    }
}

/// A run's progress on a terminal: a bar over simulated time with the wall time and an ETA,
/// on stderr, cleared at the end. Nothing where stderr is not a terminal (tests, pipes, CI).
pub struct RunProgress {
    bar: Option<indicatif::ProgressBar>,
    duration_s: f64,
}

/// Bar positions over a run: its simulated time in thousandths.
const PROGRESS_STEPS: u64 = 1000;

impl RunProgress {
    /// A bar for a run of `duration_s` simulated seconds.
    pub fn new(duration_s: f64) -> Self {
        use std::io::IsTerminal;
        let bar = (std::io::stderr().is_terminal() && duration_s > 0.0).then(|| {
            let b = indicatif::ProgressBar::new(PROGRESS_STEPS);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {percent:>3}% of the simulated time, ETA {eta}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            b
        });
        Self { bar, duration_s }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

impl Observer for RunProgress {
    fn observe(&mut self, f: &Frame) -> Result<(), String> {
        if let Some(b) = &self.bar {
            let at =
                (f.t / self.duration_s * PROGRESS_STEPS as f64).clamp(0.0, PROGRESS_STEPS as f64);
            b.set_position(at as u64);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nhsim_sim::model::kinematics::GearConstants;
    use nhsim_sim::plant::kinematic::KinematicPlant;
    use nhsim_sim::{Command, Configuration};

    /// Feeds `rows` frames of three joints and `extra` plant columns (two declared) to a trace,
    /// from frame `from` on.
    fn feed_from(
        trace: &mut TraceWriter,
        from: usize,
        rows: usize,
        extra: usize,
    ) -> Result<(), String> {
        let y = Configuration::new(&[0.1, -0.2, 0.3], 0.5);
        let plant = KinematicPlant::new(GearConstants::new(&[1.0, 1.0]).unwrap(), y);
        let column = |name: &str, motor| TraceColumn {
            name: name.into(),
            unit: "N·m",
            kind: nhsim_sim::run::columns::ColumnKind::MotorTorque { motor },
        };
        if from == 0 {
            trace.start(&[column("a", 0), column("b", 1)])?;
        }
        for i in from..from + rows {
            let x = i as f64;
            let values = [x / 7.0, -x * 1e-9, 1.0];
            trace.observe(&Frame {
                step: i,
                t: x * 1e-3,
                clock: None,
                y: &y,
                u: Command {
                    u1: x.sin(),
                    u2: 1e20 * x,
                },
                extra: &values[..extra],
                last: i + 1 == from + rows,
                plant: &plant,
            })?;
        }
        Ok(())
    }

    /// [`feed_from`] the start, with the two declared columns.
    fn feed(trace: &mut TraceWriter, rows: usize) -> Result<(), String> {
        feed_from(trace, 0, rows, 2)
    }

    /// Rows over several chunks, written on the writer's thread and on the run's, are the
    /// same text: the header, then each frame's numbers in order, one line each.
    #[test]
    fn both_writers_write_the_same_rows_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let mut texts = Vec::new();
        for threaded in [true, false] {
            let path = dir.path().join(format!("{threaded}.csv"));
            let mut trace = TraceWriter::create_on(&path, 0.0, threaded).unwrap();
            feed(&mut trace, 5000).unwrap();
            trace.finish().unwrap();
            texts.push(std::fs::read_to_string(&path).unwrap());
        }
        assert_eq!(texts[0], texts[1]);
        let lines: Vec<&str> = texts[0].lines().collect();
        assert_eq!(lines[0], "t,theta1,theta2,theta3,phi,u1,u2,a,b");
        assert_eq!(lines.len(), 5001);
        const { assert!(5000 * 9 > CHUNK_NUMBERS * 3, "the rows span several chunks") };
        for (i, line) in lines[1..].iter().enumerate() {
            let x = i as f64;
            let want = [
                x * 1e-3,
                0.1,
                -0.2,
                0.3,
                0.5,
                x.sin(),
                1e20 * x,
                x / 7.0,
                -x * 1e-9,
            ];
            let got: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(got.len(), 9, "row {i}");
            for (g, w) in got.iter().zip(want) {
                assert_eq!(g.to_bits(), w.to_bits(), "row {i}: {line}");
            }
        }
    }

    /// A trace written over an earlier run's replaces it whole (a shorter one leaves nothing
    /// of the longer behind); the earlier file is set aside, not truncated (a hard link to it
    /// still reads the earlier text), and its name is gone once the trace is finished (the
    /// link is the file's only one); a symlinked trace is written through to its target.
    #[test]
    fn a_trace_replaces_an_earlier_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trace.csv");
        let write = |path: &Path, rows: usize| {
            let mut trace = TraceWriter::create(path, 0.0).unwrap();
            feed(&mut trace, rows).unwrap();
            trace.finish().unwrap();
            std::fs::read_to_string(path).unwrap()
        };
        let long = write(&path, 3000);
        let keep = dir.path().join("keep");
        std::fs::hard_link(&path, &keep).unwrap();
        let short = write(&path, 20);
        assert_eq!(short.lines().count(), 21);
        assert!(long.len() > short.len() && long.starts_with(&short));
        assert_eq!(std::fs::read_to_string(&keep).unwrap(), long);
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            assert_eq!(std::fs::metadata(&keep).unwrap().nlink(), 1);
        }
        std::fs::remove_file(&keep).unwrap();
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names, ["trace.csv"]);
        #[cfg(unix)]
        {
            let target = dir.path().join("target.csv");
            std::fs::write(&target, &long).unwrap();
            let link = dir.path().join("link.csv");
            std::os::unix::fs::symlink(&target, &link).unwrap();
            assert_eq!(write(&link, 20), short);
            assert!(std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink());
            assert_eq!(std::fs::read_to_string(&target).unwrap(), short);
        }
    }

    /// A disk that takes nothing (/dev/full) fails the run with the file's name and the
    /// system's reason, on either writer: in the run, and then at the end again, or at the end
    /// only. A trace with no row is removed, on either writer.
    #[test]
    fn a_write_error_reaches_the_run() {
        if !Path::new("/dev/full").exists() {
            return;
        }
        for threaded in [true, false] {
            let mut trace = TraceWriter::create_on(Path::new("/dev/full"), 0.0, threaded).unwrap();
            let fed = feed(&mut trace, 20_000);
            let at_end = format!("{:#}", trace.finish().unwrap_err());
            if let Err(in_run) = fed {
                assert_eq!(in_run, at_end, "{threaded}");
            }
            assert!(
                at_end.contains("/dev/full") && at_end.contains("No space left"),
                "{threaded}: {at_end}"
            );
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.csv");
        for threaded in [true, false] {
            TraceWriter::create_on(&path, 0.0, threaded)
                .unwrap()
                .finish()
                .unwrap();
            assert!(!path.exists(), "{threaded}");
        }
    }

    /// A frame whose numbers do not fit the header stops the run and is not written; the rows
    /// before it are, and `finish` reports the same error. A trace dropped without `finish`
    /// (an early return) still holds every row it was given.
    #[test]
    fn a_bad_row_is_refused_and_a_dropped_trace_is_kept() {
        let dir = tempfile::tempdir().unwrap();
        for threaded in [true, false] {
            let path = dir.path().join(format!("bad{threaded}.csv"));
            let mut trace = TraceWriter::create_on(&path, 0.0, threaded).unwrap();
            feed(&mut trace, 10).unwrap();
            let refused = feed_from(&mut trace, 10, 1, 3).unwrap_err();
            assert!(
                refused.contains("a row of 10 numbers under a header of 9"),
                "{refused}"
            );
            assert_eq!(feed_from(&mut trace, 11, 1, 2).unwrap_err(), refused);
            assert_eq!(format!("{:#}", trace.finish().unwrap_err()), refused);
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(
                text.lines().count(),
                11,
                "{threaded}: the header and ten rows"
            );
            assert!(text.lines().all(|l| l.split(',').count() == 9), "{text}");

            let path = dir.path().join(format!("dropped{threaded}.csv"));
            {
                let mut trace = TraceWriter::create_on(&path, 0.0, threaded).unwrap();
                feed(&mut trace, 1000).unwrap();
            }
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(text.lines().count(), 1001, "{threaded}");
            assert!(text.ends_with('\n') && text.lines().last().unwrap().starts_with("0.999,"));
        }
    }

    fn text(x: f64) -> String {
        let mut out = Vec::new();
        write_number(&mut out, &mut zmij::Buffer::new(), x).unwrap();
        String::from_utf8(out).unwrap()
    }

    /// The trace's numbers are the shortest text that reads back as the same f64, in one
    /// notation: plain decimals at moderate magnitudes, an exponent without a plus sign beyond.
    #[test]
    fn numbers_are_written_shortest_and_read_back_exactly() {
        for (x, want) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (42.432438688400794, "42.432438688400794"),
            (0.001, "0.001"),
            (1.5e-7, "1.5e-7"),
            (-2.5e-320, "-2.5e-320"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e16"),
            (-1.2345678901234568e17, "-1.2345678901234568e17"),
            (f64::MAX, "1.7976931348623157e308"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(text(x), want, "{x:e}");
        }
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..100_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = f64::from_bits(s);
            if x.is_finite() {
                let t = text(x);
                assert!(!t.contains('+'), "{t}");
                assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{t}");
            }
        }
    }
}
