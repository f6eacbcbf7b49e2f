//! The page (docs/web.md) in headless Chromium on SwiftShader's WebGPU: served here on
//! 127.0.0.1, driven over the DevTools protocol, it must start, draw frames of a live
//! simulation with its panel, open a scene file from its picker or a drop, answer its
//! keys, verify the GPU against the CPU reference (`?verify`), and say what is wrong in
//! one line. Skipped where Chromium or the built page (scripts/web.sh build) is
//! missing, except under CI. One browser at a time: they share two cores, and the ball
//! test's 30 s are wall time.

use std::io::{BufRead as _, BufReader, Read as _, Write as _};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const CHROMIUM: &str = "/usr/bin/chromium";

/// Held by each test while its browser runs.
static ONE_BROWSER: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn one_browser() -> std::sync::MutexGuard<'static, ()> {
    ONE_BROWSER.lock().unwrap_or_else(|e| e.into_inner())
}

/// A test's page: the built page served on a port of its own, in a browser of its own
/// (one at a time), at `query` (`None`: a blank page). Tests bind the turn first and the
/// page last, so the page's connection goes first, then the browser, then the turn.
struct Session {
    page: Page,
    port: u16,
    _browser: Browser,
    _one: std::sync::MutexGuard<'static, ()>,
}

/// The test's session, or `None` where it cannot run (a failure under CI).
fn session(query: Option<&str>) -> Option<Session> {
    if !ready() {
        return None;
    }
    let one = one_browser();
    let port = serve(page_dir());
    let url = query.map_or("about:blank".to_string(), |q| format!("http://127.0.0.1:{port}/{q}"));
    let browser = Browser::open(&url);
    let page = browser.page();
    Some(Session { page, port, _browser: browser, _one: one })
}

fn page_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/web")
}

/// Chromium and the built page, or why the test cannot run (a failure under CI).
fn ready() -> bool {
    let missing = if !Path::new(CHROMIUM).exists() {
        Some(format!("no {CHROMIUM} (apt install chromium)"))
    } else if !page_dir().join("pkg/sphview_web_bg.wasm").exists() {
        Some(format!("no page in {} (scripts/web.sh build)", page_dir().display()))
    } else {
        None
    };
    match missing {
        None => true,
        Some(why) if std::env::var_os("CI").is_some() => panic!("CI is set and the browser test cannot run: {why}"),
        Some(why) => {
            eprintln!("skipping the browser test: {why}");
            false
        }
    }
}

/// Serves `dir` on 127.0.0.1 (GET only) from a thread; the port.
fn serve(dir: PathBuf) -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").expect("a loopback port");
    let port = listener.local_addr().expect("its address").port();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || answer(stream, &dir));
        }
    });
    port
}

fn answer(mut stream: TcpStream, dir: &Path) {
    let mut line = String::new();
    if BufReader::new(&stream).read_line(&mut line).is_err() {
        return;
    }
    let path = line.split_whitespace().nth(1).unwrap_or("/").split('?').next().unwrap_or("/");
    let rel = if path == "/" { "index.html" } else { path.trim_start_matches('/') };
    let file = dir.join(rel);
    let inside = !rel.split('/').any(|c| c == "..");
    let (status, body) = match std::fs::read(&file) {
        Ok(b) if inside => ("200 OK", b),
        _ => ("404 Not Found", Vec::new()),
    };
    let kind = match file.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html",
        Some("js") => "text/javascript",
        Some("wasm") => "application/wasm",
        _ => "application/octet-stream",
    };
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    );
    let _ = stream.write_all(head.as_bytes()).and_then(|_| stream.write_all(&body));
}

/// Headless Chromium with WebGPU on SwiftShader, its DevTools on a loopback port.
struct Browser {
    child: Child,
    _profile: tempfile::TempDir,
    devtools: u16,
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Browser {
    fn open(url: &str) -> Browser {
        let profile = tempfile::tempdir().expect("a profile folder");
        let mut child = Command::new(CHROMIUM)
            .args([
                "--headless=new",
                "--no-sandbox",
                "--enable-unsafe-webgpu",
                "--use-angle=vulkan",
                "--enable-features=Vulkan",
                // Chromium's own SwiftShader: on lavapipe its canvas cannot present.
                "--use-vulkan=swiftshader",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
                "--window-size=1300,850",
                "--remote-debugging-address=127.0.0.1",
                "--remote-debugging-port=0",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg(url)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("chromium starts");
        let stderr = child.stderr.take().expect("its stderr");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if let Some(rest) = line.strip_prefix("DevTools listening on ws://127.0.0.1:") {
                    let _ = tx.send(rest.split('/').next().and_then(|p| p.parse::<u16>().ok()));
                }
            }
        });
        let devtools = rx.recv_timeout(Duration::from_secs(30)).ok().flatten().expect("chromium's DevTools port");
        Browser { child, _profile: profile, devtools }
    }

    /// The page's DevTools connection.
    fn page(&self) -> Page {
        let t0 = Instant::now();
        let ws = loop {
            let targets: serde_json::Value = serde_json::from_slice(&self.get("/json/list")).expect("DevTools' JSON");
            let page = targets.as_array().and_then(|t| t.iter().find(|t| t["type"] == "page").cloned());
            if let Some(url) = page.as_ref().and_then(|t| t["webSocketDebuggerUrl"].as_str()) {
                break url.to_string();
            }
            assert!(t0.elapsed() < Duration::from_secs(30), "no page target: {targets}");
            std::thread::sleep(Duration::from_millis(200));
        };
        let (socket, _) = tungstenite::connect(ws).expect("the page's DevTools socket");
        if let tungstenite::stream::MaybeTlsStream::Plain(s) = socket.get_ref() {
            // A page whose thread is stuck fails the test instead of hanging it.
            s.set_read_timeout(Some(Duration::from_secs(60))).expect("a read timeout");
        }
        Page { socket, next: 0 }
    }

    /// The body of DevTools' HTTP answer to GET `path` (read to its length: the
    /// connection stays open).
    fn get(&self, path: &str) -> Vec<u8> {
        let mut s = TcpStream::connect(("127.0.0.1", self.devtools)).expect("the DevTools port");
        s.set_read_timeout(Some(Duration::from_secs(30))).expect("a read timeout");
        write!(s, "GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{}\r\n\r\n", self.devtools).expect("a request");
        let mut r = BufReader::new(s);
        let mut length = 0;
        loop {
            let mut line = String::new();
            r.read_line(&mut line).expect("a header line");
            if line.trim().is_empty() {
                break;
            }
            if let Some((k, v)) = line.split_once(':')
                && k.eq_ignore_ascii_case("content-length")
            {
                length = v.trim().parse().expect("a length");
            }
        }
        let mut body = vec![0; length];
        r.read_exact(&mut body).expect("the body");
        body
    }
}

struct Page {
    socket: tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<TcpStream>>,
    next: u64,
}

impl Page {
    fn call(&mut self, method: &str, params: serde_json::Value) -> serde_json::Value {
        self.next += 1;
        let id = self.next;
        let msg = serde_json::json!({ "id": id, "method": method, "params": params });
        self.socket.send(tungstenite::Message::text(msg.to_string())).expect("a DevTools call");
        loop {
            let reply = self.socket.read().expect("a DevTools reply");
            let Ok(text) = reply.to_text() else { continue };
            let v: serde_json::Value = serde_json::from_str(text).expect("DevTools' JSON");
            if v["id"] == id {
                return v["result"].clone();
            }
        }
    }

    /// `expr` evaluated in the page, as JSON.
    fn eval(&mut self, expr: &str) -> serde_json::Value {
        let r = self.call("Runtime.evaluate", serde_json::json!({ "expression": expr, "returnByValue": true }));
        r["result"]["value"].clone()
    }

    /// Presses and releases a key in the focused canvas (`text` for a printable one).
    fn key(&mut self, key: &str, code: &str, vk: u32, text: Option<&str>) {
        let down = if text.is_some() { "keyDown" } else { "rawKeyDown" };
        let mut ev = serde_json::json!({ "type": down, "key": key, "code": code, "windowsVirtualKeyCode": vk });
        if let Some(t) = text {
            ev["text"] = t.into();
        }
        self.call("Input.dispatchKeyEvent", ev.clone());
        ev["type"] = "keyUp".into();
        ev.as_object_mut().expect("an object").remove("text");
        self.call("Input.dispatchKeyEvent", ev);
    }

    /// Gives the page's file input `file`, as a user's pick does.
    fn pick_file(&mut self, file: &Path) {
        let root = self.call("DOM.getDocument", serde_json::json!({}))["root"]["nodeId"].clone();
        let input = self.call("DOM.querySelector", serde_json::json!({ "nodeId": root, "selector": "#scene-file" }));
        let r = self.call(
            "DOM.setFileInputFiles",
            serde_json::json!({ "nodeId": input["nodeId"], "files": [file.display().to_string()] }),
        );
        assert!(r.is_object(), "DevTools refused the file: {r}");
    }

    /// Drags `file` onto the canvas and drops it there, as a user does.
    fn drop_file(&mut self, file: &Path, at: (f64, f64)) {
        let data = serde_json::json!({ "items": [], "files": [file.display().to_string()], "dragOperationsMask": 1 });
        for kind in ["dragEnter", "dragOver", "drop"] {
            self.call(
                "Input.dispatchDragEvent",
                serde_json::json!({ "type": kind, "x": at.0, "y": at.1, "data": data }),
            );
        }
    }

    fn screenshot(&mut self) -> image::RgbaImage {
        let r = self.call("Page.captureScreenshot", serde_json::json!({ "format": "png" }));
        use base64::Engine as _;
        let png =
            base64::engine::general_purpose::STANDARD.decode(r["data"].as_str().expect("PNG data")).expect("base64");
        image::load_from_memory(&png).expect("a PNG").to_rgba8()
    }
}

const STATE: &str = "JSON.stringify({ frames: window.sphviewFrames || null, \
    verify: window.sphviewVerify || null, search: location.search, \
    status: document.getElementById('status').textContent, \
    error: document.getElementById('status').hasAttribute('data-error') })";

/// Waits until `done` holds for the page's state (or an error shows), at most `secs`.
fn wait(page: &mut Page, secs: u64, done: impl Fn(&serde_json::Value) -> bool) -> serde_json::Value {
    let t0 = Instant::now();
    loop {
        let text = page.eval(STATE);
        let state: serde_json::Value = serde_json::from_str(text.as_str().unwrap_or("{}")).unwrap_or_default();
        if done(&state) || state["error"] == true || t0.elapsed() > Duration::from_secs(secs) {
            return state;
        }
        std::thread::sleep(Duration::from_millis(250));
    }
}

#[test]
fn the_page_simulates_and_draws_the_fluid_with_its_panel() {
    let Some(Session { _one, _browser, mut page, .. }) = session(Some("?scene=thesis-3d")) else { return };
    let t0 = Instant::now();
    let first = wait(&mut page, 60, |s| s["frames"]["frames"].as_f64().is_some_and(|f| f >= 1.0));
    println!("first frame after {:.1} s: {first}", t0.elapsed().as_secs_f64());
    assert!(first["error"] == false && !first["frames"].is_null(), "the page drew no frame: {first}");
    let later = wait(&mut page, 60, |s| s["frames"]["simulated"].as_f64().is_some_and(|t| t >= 1.0));
    println!("then: {later}");
    assert!(later["error"] == false, "the page stopped: {}", later["status"]);
    let f = &later["frames"];
    let simulated = f["simulated"].as_f64().unwrap_or(0.0);
    assert!(simulated >= 1.0, "1 simulated s not reached in 60 s of wall time: {f}");
    let fps = f["frames"].as_f64().unwrap_or(0.0) / f["wall"].as_f64().unwrap_or(1.0).max(1e-9);
    println!("{fps:.1} frames/s, {:.3} simulated s per wall s", simulated / f["wall"].as_f64().unwrap_or(1.0));
    let shot = page.screenshot();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("browser.png");
    shot.save(&out).expect("the screenshot saved");
    println!("screenshot: {}", out.display());
    check_picture(&shot, canvas_rect(&mut page));
}

/// The canvas's place in the screenshot (CSS pixels: the screenshot's).
fn canvas_rect(page: &mut Page) -> [u32; 4] {
    let r = page.eval(
        "(() => { const r = document.getElementById('sphview').getBoundingClientRect(); \
        return [r.left, r.top, r.width, r.height].map(Math.round); })()",
    );
    let v: Vec<u32> =
        r.as_array().expect("the canvas's rectangle").iter().map(|x| x.as_f64().unwrap_or(0.0) as u32).collect();
    [v[0], v[1], v[2], v[3]]
}

/// Within the canvas `rect`: the fluid (water-blue pixels, the speed ramp's low end,
/// away from the panel) and the panel (egui's dark grey with light text, top left).
fn check_picture(img: &image::RgbaImage, rect: [u32; 4]) {
    let [x0, y0, w, h] = rect;
    let count = |xs: std::ops::Range<u32>, ys: std::ops::Range<u32>, f: &dyn Fn([u8; 4]) -> bool| {
        ys.flat_map(|y| xs.clone().map(move |x| (x, y)))
            .filter(|&(x, y)| x < img.width() && y < img.height() && f(img.get_pixel(x, y).0))
            .count()
    };
    let blue = count(x0 + 340..x0 + w, y0..y0 + h, &|p| p[2] as i32 > p[0] as i32 + 60 && p[2] > 150);
    let (px, py) = (x0 + 10..x0 + 320, y0 + 10..y0 + 470);
    let panel = count(px.clone(), py.clone(), &|p| (20..=40).contains(&p[0]) && p[0] == p[1] && p[1] == p[2]);
    let text = count(px, py, &|p| p.iter().take(3).all(|&c| c > 170));
    println!("canvas {rect:?}: water-blue pixels {blue}, panel grey {panel}, panel text {text}");
    assert!(blue > 2000, "no fluid drawn: {blue} water-blue pixels");
    assert!(panel > 50_000 && text > 300, "no panel: {panel} panel-grey pixels, {text} text pixels");
}

#[test]
fn the_page_names_a_scene_it_does_not_have() {
    let Some(Session { _one, _browser, mut page, .. }) = session(Some("?scene=nonesuch")) else { return };
    let state = wait(&mut page, 60, |s| s["error"] == true);
    let status = state["status"].as_str().unwrap_or("");
    assert!(status.contains("?scene=nonesuch names no built-in scene") && !status.contains('\n'), "{state}");
}

/// `name` in this folder (tests/view/).
fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/view").join(name)
}

fn frames_at_least(s: &serde_json::Value, n: f64) -> bool {
    s["frames"]["frames"].as_f64().is_some_and(|f| f >= n)
}

fn simulated(s: &serde_json::Value) -> f64 {
    s["frames"]["simulated"].as_f64().unwrap_or(f64::NAN)
}

/// How round the fluid's silhouette is in the canvas `rect` (right of the panel): the
/// area its rows span (the gaps between drawn particles filled) over the disc through the
/// 99th percentile of its pixels' distance from their centroid. A disc gives about 1, a
/// square seen face on 2/π ≈ 0.64.
fn roundness(img: &image::RgbaImage, rect: [u32; 4]) -> f64 {
    let [x0, y0, w, h] = rect;
    // The speed ramp's blue end, lit or in shade: blue well above red.
    let fluid = |x: u32, y: u32| {
        let p = img.get_pixel(x, y).0;
        p[2] as i32 > p[0] as i32 + 60
    };
    let (xs, ys) = (x0 + 340..(x0 + w).min(img.width()), y0..(y0 + h).min(img.height()));
    let mut pts = Vec::new();
    let mut area = 0.0;
    for y in ys {
        let row: Vec<u32> = xs.clone().filter(|&x| fluid(x, y)).collect();
        if let (Some(a), Some(b)) = (row.first(), row.last()) {
            area += f64::from(b - a + 1);
        }
        pts.extend(row.into_iter().map(|x| (f64::from(x), f64::from(y))));
    }
    assert!(pts.len() > 500, "no fluid drawn: {} water-blue pixels", pts.len());
    let n = pts.len() as f64;
    let (cx, cy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let mut d: Vec<f64> = pts.iter().map(|p| (p.0 - cx).hypot(p.1 - cy)).collect();
    d.sort_by(f64::total_cmp);
    let r = d[(0.99 * (d.len() - 1) as f64) as usize];
    area / (std::f64::consts::PI * r * r)
}

fn save(img: &image::RgbaImage, name: &str) {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    img.save(&out).expect("the screenshot saved");
    println!("screenshot: {}", out.display());
}

#[test]
fn a_scene_file_picked_in_the_page_forms_its_ball_within_30_s() {
    let Some(Session { _one, _browser, mut page, .. }) = session(Some("?particles=100")) else { return };
    let up = wait(&mut page, 60, |s| frames_at_least(s, 1.0));
    assert!(up["error"] == false && frames_at_least(&up, 1.0), "the page did not start: {up}");
    // The file's 120 particles start as an oblong slab and are a ball by 0.75 simulated s
    // (its central force holds them until 2 s).
    let t0 = Instant::now();
    page.pick_file(&fixture("ball.toml"));
    let first = wait(&mut page, 30, |s| s["search"] == "?file" && frames_at_least(s, 1.0));
    println!("first frame of the picked file after {:.1} s", t0.elapsed().as_secs_f64());
    assert!(first["error"] == false && first["search"] == "?file", "the picked file did not start: {first}");
    let start = page.screenshot();
    let rect = canvas_rect(&mut page);
    let left = Duration::from_secs(30).saturating_sub(t0.elapsed()).as_secs().max(1);
    let formed = wait(&mut page, left, |s| simulated(s) >= 0.75);
    let took = t0.elapsed().as_secs_f64();
    let end = page.screenshot();
    save(&start, "browser-ball-start.png");
    save(&end, "browser-ball-formed.png");
    println!("picked at 0 s, first frame {first}, 0.75 simulated s after {took:.1} s: {formed}");
    assert!(formed["error"] == false, "the page stopped: {}", formed["status"]);
    assert!(simulated(&formed) >= 0.75, "the ball's 0.75 simulated s took more than 30 s of wall time: {formed}");
    let (r0, r1) = (roundness(&start, rect), roundness(&end, rect));
    println!("roundness: slab {r0:.2}, ball {r1:.2}");
    assert!(r0 < 0.75, "the slab already looks round ({r0:.2}): the measure cannot tell");
    assert!(r1 > 0.8, "no ball formed: roundness {r1:.2}");
}

#[test]
fn the_page_answers_its_keys() {
    let Some(Session { _one, _browser, mut page, .. }) = session(Some("?scene=thesis-3d&particles=125")) else {
        return;
    };
    let running = wait(&mut page, 60, |s| simulated(s) >= 0.2);
    assert!(running["error"] == false && simulated(&running) >= 0.2, "the page is not running: {running}");
    let panel = |page: &mut Page| {
        let img = page.screenshot();
        let [x0, y0, ..] = canvas_rect(page);
        (y0 + 10..y0 + 470)
            .flat_map(|y| (x0 + 10..x0 + 320).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = img.get_pixel(x, y).0;
                (20..=40).contains(&p[0]) && p[0] == p[1] && p[1] == p[2]
            })
            .count()
    };
    let settle = || std::thread::sleep(Duration::from_millis(1500));
    let shown = panel(&mut page);
    page.key("Tab", "Tab", 9, None);
    settle();
    let hidden = panel(&mut page);
    println!("panel-grey pixels: {shown} shown, {hidden} after Tab");
    assert!(shown > 50_000 && hidden < shown / 10, "Tab did not hide the panel: {shown} → {hidden}");
    page.key(" ", "Space", 32, Some(" "));
    settle();
    let paused = simulated(&wait(&mut page, 0, |_| true));
    settle();
    let still = simulated(&wait(&mut page, 0, |_| true));
    println!("after space: {paused} s, then {still} s");
    assert!(paused >= 0.2 && still == paused, "space did not pause: {paused} → {still}");
    page.key("r", "KeyR", 82, Some("r"));
    settle();
    let restarted = simulated(&wait(&mut page, 0, |_| true));
    page.key(" ", "Space", 32, Some(" "));
    settle();
    let resumed = wait(&mut page, 10, |s| simulated(s) > restarted + 0.01);
    println!("after r: {restarted} s; after space: {resumed}");
    assert!(restarted < paused - 0.1, "r did not restart: {paused} → {restarted}");
    assert!(simulated(&resumed) > restarted + 0.01 && resumed["error"] == false, "space did not resume: {resumed}");
}

#[test]
fn a_bad_scene_file_dropped_on_the_page_is_named_in_one_line() {
    let Some(Session { _one, _browser, mut page, .. }) = session(Some("?particles=100")) else { return };
    let dir = tempfile::tempdir().expect("a folder");
    let bad = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(fixture("ball.toml")).expect("the fixture");
    std::fs::write(&bad, text.replace("dimension = 3", "dimension = 4")).expect("the bad file written");
    let up = wait(&mut page, 60, |s| frames_at_least(s, 1.0));
    assert!(up["error"] == false, "the page did not start: {up}");
    let [x0, y0, w, h] = canvas_rect(&mut page);
    page.drop_file(&bad, (f64::from(x0 + w / 2), f64::from(y0 + h / 2)));
    let state = wait(&mut page, 10, |s| s["error"] == true);
    let status = state["status"].as_str().unwrap_or("");
    println!("{status}");
    assert!(
        status.starts_with("error: bad.toml:") && status.contains("dimension") && !status.contains('\n'),
        "the drop's error is not the one-line file:line error: {state}"
    );
    assert!(state["search"] != "?file", "a bad file replaced the running scene: {state}");
}

#[test]
fn the_verify_page_holds_the_gpu_to_the_cpu_reference() {
    let Some(Session { _one, _browser, mut page, port }) = session(None) else { return };
    // A weakly compressible scene at the page's 500, and the incompressible solver.
    for (scene, particles) in [("thesis-3d", 500), ("dam-break-2d-dfsph", 400)] {
        let url = format!("http://127.0.0.1:{port}/?verify&scene={scene}&particles={particles}");
        page.call("Page.navigate", serde_json::json!({ "url": url }));
        let t0 = Instant::now();
        let done =
            wait(&mut page, 180, |s| !s["verify"].is_null() && s["search"].as_str().is_some_and(|q| q.contains(scene)));
        println!("{scene}: verified in {:.1} s: {done}", t0.elapsed().as_secs_f64());
        let v = &done["verify"];
        assert!(!v.is_null(), "{scene}: the verify page gave no result: {done}");
        let cells = page.eval("document.querySelectorAll('#verify td').length").as_f64().unwrap_or(0.0);
        let beyond = page.eval("document.querySelectorAll('#verify tr.beyond').length").as_f64().unwrap_or(-1.0);
        let rows = v["rows"].as_f64().unwrap_or(0.0);
        assert!(rows >= 10.0 && cells >= 5.0 * rows, "{scene}: the tables show {cells} cells for {rows} rows");
        assert!(v["particles"].as_f64().is_some_and(|n| n > 0.0 && n <= 1.2 * particles as f64), "{done}");
        assert!(
            v["failures"].as_array().is_some_and(|f| f.is_empty()) && beyond == 0.0,
            "{scene}: beyond the bounds: {done}"
        );
        let status = done["status"].as_str().unwrap_or("");
        assert!(status.contains("all within bounds") && done["error"] == false, "{scene}: {done}");
    }
}

#[test]
fn the_page_runs_the_incompressible_solver() {
    let Some(Session { _one, _browser, mut page, .. }) = session(Some("?scene=dam-break-2d-dfsph&particles=400"))
    else {
        return;
    };
    let state = wait(&mut page, 60, |s| simulated(s) >= 0.05);
    println!("{state}");
    assert!(state["error"] == false && simulated(&state) >= 0.05, "DFSPH did not run in the page: {state}");
    assert!(state["frames"]["stopped"].is_null(), "the health check stopped it: {state}");
    let shot = page.screenshot();
    save(&shot, "browser-dfsph.png");
    check_picture(&shot, canvas_rect(&mut page));
}
