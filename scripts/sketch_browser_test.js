#!/usr/bin/env node
// The sketch page in headless Chromium, as a user would use it: write the
// page with `drape sketch new`, load a reference picture and move and size it
// over the body, draw the five strokes (by mouse, pen and finger), undo a
// wrong one, press Save, and feed the downloaded JSON to `drape sketch`; the
// script it writes must pass `drape fmt --check` and `drape check`.
//
//   NODE_PATH=build/release/node/node_modules \
//     node scripts/sketch_browser_test.js build/release/drape OUT_DIR [--screenshot docs/sketch/page.png]
//
// The strokes are tests/sketch/cases/dhoti_tucked_back.json's, drawn through
// the page; the picture is drawn to match them. Needs playwright-core and
// /usr/bin/chromium (or $CHROMIUM).
"use strict";
const { chromium } = require("playwright-core");
const { execFileSync } = require("child_process");
const fs = require("fs");
const path = require("path");

const [drape, outDir] = process.argv.slice(2);
const shotAt = process.argv.indexOf("--screenshot");
const screenshot = shotAt > 0 ? process.argv[shotAt + 1] : null;
if (!drape || !outDir) {
  console.error("usage: sketch_browser_test.js DRAPE OUT_DIR [--screenshot FILE]");
  process.exit(2);
}
const repo = path.resolve(__dirname, "..");
const caseName = "dhoti_tucked_back";
const strokesIn = JSON.parse(fs.readFileSync(path.join(repo, "tests/sketch/cases", caseName + ".json"), "utf8"));
const byKind = Object.fromEntries(strokesIn.strokes.map(s => [s.kind, s.points]));

function run(args) {
  return execFileSync(drape, args, { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
}
function fail(msg) {
  console.error("sketch browser test: FAILED: " + msg);
  process.exit(1);
}
function check(cond, msg) { if (!cond) fail(msg); }

// A picture of the drape, drawn in a blank page: the garment's outline follows
// the strokes (so the strokes trace it), at 200 px/m with the body's origin at
// (PIC_X0, PIC_Y0).
const PIC_PPM = 200, PIC_W = 300, PIC_H = 400, PIC_X0 = 150, PIC_Y0 = 380;
async function drawPicture(page, file) {
  const url = await page.evaluate(({ s, ppm, w, h, x0, y0 }) => {
    const c = document.createElement("canvas");
    c.width = w; c.height = h;
    const g = c.getContext("2d");
    const P = p => [x0 + p[0] * ppm, y0 - p[1] * ppm];
    g.fillStyle = "#e9e4da"; g.fillRect(0, 0, w, h);
    // A figure: head, torso, arms and legs.
    g.fillStyle = "#b98a6a";
    g.beginPath(); g.arc(...P([0, 1.58]), 0.1 * ppm, 0, 7); g.fill();
    g.fillRect(...P([-0.17, 1.42]), 0.34 * ppm, 0.45 * ppm);
    g.lineWidth = 0.08 * ppm; g.strokeStyle = "#b98a6a"; g.lineCap = "round";
    g.beginPath(); g.moveTo(...P([0.17, 1.38])); g.lineTo(...P([0.38, 0.85])); g.stroke();
    g.beginPath(); g.moveTo(...P([-0.17, 1.38])); g.lineTo(...P([-0.38, 0.85])); g.stroke();
    g.beginPath(); g.moveTo(...P([0.1, 0.5])); g.lineTo(...P([0.13, 0.03])); g.stroke();
    g.beginPath(); g.moveTo(...P([-0.1, 0.5])); g.lineTo(...P([-0.13, 0.03])); g.stroke();
    // The dhoti: from the waistline down both sides to the hems, with its border.
    // Down the left side (the height stroke), along the left leg's hem from
    // outside in, up between the legs, along the right leg's picked-up hem
    // out, and up the right side to the waist.
    const outline = [].concat(s.width, s.height, s.first_bottom.slice().reverse(), [[0, 0.62]],
                              s.second_bottom, [[-0.23, 0.7]]);
    g.fillStyle = "#f6efdc"; g.strokeStyle = "#8a1c1c"; g.lineWidth = 5;
    g.beginPath(); outline.forEach((p, i) => (i ? g.lineTo(...P(p)) : g.moveTo(...P(p)))); g.closePath();
    g.fill(); g.stroke();
    g.strokeStyle = "#d9cfb4"; g.lineWidth = 2;  // a few folds
    for (const x of [-0.04, 0, 0.04]) { g.beginPath(); g.moveTo(...P([x, 1.0])); g.lineTo(...P([x * 1.5, 0.55])); g.stroke(); }
    return c.toDataURL("image/png");
  }, { s: byKind, ppm: PIC_PPM, w: PIC_W, h: PIC_H, x0: PIC_X0, y0: PIC_Y0 });
  fs.writeFileSync(file, Buffer.from(url.split(",")[1], "base64"));
}

(async () => {
  const t0 = Date.now();
  fs.mkdirSync(outDir, { recursive: true });
  const html = path.resolve(outDir, "sketch.html");
  run(["sketch", "new", "-o", html]);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu"],
  });
  try {
    const context = await browser.newContext({ acceptDownloads: true, hasTouch: true, viewport: { width: 1000, height: 820 } });
    const page = await context.newPage();
    const errors = [];
    page.on("pageerror", e => errors.push(String(e)));
    page.on("console", m => { if (m.type() === "error") errors.push(m.text()); });
    // Nothing is fetched: any request but the page itself and data: URLs is an error.
    page.on("request", r => {
      const u = r.url();
      if (!u.startsWith("file://") && !u.startsWith("data:") && !u.startsWith("blob:")) errors.push("fetched " + u);
    });

    // The reference picture.
    const picture = path.resolve(outDir, "reference.png");
    await page.goto("about:blank");
    await drawPicture(page, picture);
    await page.goto("file://" + html);
    await page.waitForFunction(() => views.front.bg.complete && views.side.bg.complete);
    await page.setInputFiles("#picture", picture);
    await page.waitForFunction(() => state.pic !== null);
    const cfg = await page.evaluate(() => cfg);
    const ppm = cfg.pixels_per_metre;

    // Body point -> page (CSS) coordinates on a view.
    async function client(view, p) {
      return page.evaluate(({ view, p }) => {
        const v = views[view], q = toPixel(v, p), r = v.canvas.getBoundingClientRect();
        return [r.left + q[0] * r.width / v.canvas.width, r.top + q[1] * r.height / v.canvas.height];
      }, { view, p });
    }
    // Size the picture to the page's scale, then drag it so its origin meets the body's.
    const fit = await page.evaluate(() => state.pic.fit);
    await page.evaluate(percent => {
      const s = document.getElementById("pic-size");
      s.value = percent;
      s.dispatchEvent(new Event("input"));
    }, (100 * ppm) / PIC_PPM / fit);
    const pic = await page.evaluate(() => ({ x: state.pic.x, y: state.pic.y, scale: state.pic.scale }));
    check(Math.abs(pic.scale - ppm / PIC_PPM) < 0.02, `the picture's size is ${pic.scale}, not ${ppm / PIC_PPM}`);
    const target = await page.evaluate(() => toPixel(views.front, [0, 0]));
    const scaleCss = await page.evaluate(() => views.front.canvas.getBoundingClientRect().width / views.front.canvas.width);
    const from = await client("front", [0, 1.0]);
    const dx = (target[0] - PIC_X0 * pic.scale - pic.x) * scaleCss, dy = (target[1] - PIC_Y0 * pic.scale - pic.y) * scaleCss;
    await page.mouse.move(from[0], from[1]);
    await page.mouse.down();
    await page.mouse.move(from[0] + dx / 2, from[1] + dy / 2, { steps: 4 });
    await page.mouse.move(from[0] + dx, from[1] + dy, { steps: 4 });
    await page.mouse.up();
    const moved = await page.evaluate(() => ({ x: state.pic.x, y: state.pic.y }));
    check(Math.abs(moved.x + PIC_X0 * pic.scale - target[0]) < 2 && Math.abs(moved.y + PIC_Y0 * pic.scale - target[1]) < 2,
          "the picture did not move to the body's origin");

    // Points along a polyline, about 2 px apart on the canvas.
    function dense(points) {
      const out = [];
      for (let i = 0; i + 1 < points.length; ++i) {
        const a = points[i], b = points[i + 1];
        const n = Math.max(1, Math.ceil((Math.hypot(b[0] - a[0], b[1] - a[1]) * ppm) / 2));
        for (let k = 0; k < n; ++k) out.push([a[0] + ((b[0] - a[0]) * k) / n, a[1] + ((b[1] - a[1]) * k) / n]);
      }
      out.push(points[points.length - 1]);
      return out;
    }
    async function choose(kind) { await page.click("#kind-" + kind); }
    async function byMouse(view, points) {
      const pts = dense(points);
      const first = await client(view, pts[0]);
      await page.mouse.move(first[0], first[1]);
      await page.mouse.down();
      for (const p of pts.slice(1)) { const c = await client(view, p); await page.mouse.move(c[0], c[1]); }
      await page.mouse.up();
    }
    async function byPen(view, points) {
      // A pen: pointer events with pointerType "pen", as a tablet sends them.
      const pts = [];
      for (const p of dense(points)) pts.push(await client(view, p));
      await page.evaluate(({ view, pts }) => {
        const c = views[view].canvas;
        const ev = (type, p) => new PointerEvent(type, { pointerId: 7, pointerType: "pen", isPrimary: true, pressure: 0.5,
                                                         clientX: p[0], clientY: p[1], button: 0, buttons: 1, bubbles: true });
        c.dispatchEvent(ev("pointerdown", pts[0]));
        for (const p of pts.slice(1)) c.dispatchEvent(ev("pointermove", p));
        c.dispatchEvent(ev("pointerup", pts[pts.length - 1]));
      }, { view, pts });
    }
    const cdp = await context.newCDPSession(page);
    async function byFinger(view, points) {
      // A finger: real touch input through the browser (touch-action: none keeps it from scrolling).
      const pts = [];
      for (const p of dense(points)) pts.push(await client(view, p));
      const tp = p => [{ x: p[0], y: p[1], id: 1, radiusX: 2, radiusY: 2, force: 1 }];
      await cdp.send("Input.dispatchTouchEvent", { type: "touchStart", touchPoints: tp(pts[0]) });
      for (const p of pts.slice(1)) await cdp.send("Input.dispatchTouchEvent", { type: "touchMove", touchPoints: tp(p) });
      await cdp.send("Input.dispatchTouchEvent", { type: "touchEnd", touchPoints: [] });
    }

    await choose("width");
    await byMouse("front", byKind.width);
    // A wrong width stroke, drawn over the first and undone.
    await choose("width");
    await byMouse("front", [[-0.1, 1.3], [0.1, 1.3]]);
    check((await page.evaluate(() => state.strokes.filter(s => s.kind === "width").length)) === 1, "a second width stroke did not replace the first");
    await page.click("#undo");
    const widthY = await page.evaluate(() => state.strokes.find(s => s.kind === "width").points[0][1]);
    check(Math.abs(widthY - byKind.width[0][1]) < 0.01, "undo did not bring back the first width stroke");
    await choose("depth");
    await byMouse("side", byKind.depth);
    await choose("height");
    await byPen("front", byKind.height);
    await choose("first_bottom");
    await byFinger("front", byKind.first_bottom);
    await choose("second_bottom");
    await byFinger("front", byKind.second_bottom);
    const kinds = await page.evaluate(() => state.strokes.map(s => s.kind + ":" + s.points.length));
    check(kinds.length === 5, "expected five strokes, have " + kinds.join(", "));

    if (screenshot) {
      await choose("second_bottom");
      await page.screenshot({ path: screenshot, fullPage: true });
    }
    const [download] = await Promise.all([page.waitForEvent("download"), page.click("#save")]);
    const saved = path.resolve(outDir, "strokes.json");
    await download.saveAs(saved);
    check(errors.length === 0, "the page reported: " + errors.join("; "));

    // The saved strokes are in body coordinates: the drawn geometry comes back.
    const doc = JSON.parse(fs.readFileSync(saved, "utf8"));
    check(doc.format === "drape-sketch" && doc.strokes.length === 5, "the saved JSON is not the five strokes");
    for (const s of doc.strokes) {
      const want = byKind[s.kind];
      const ends = [[s.points[0], want[0]], [s.points[s.points.length - 1], want[want.length - 1]]];
      for (const [got, w] of ends)
        check(Math.hypot(got[0] - w[0], got[1] - w[1]) < 0.01, `the ${s.kind} stroke ends at ${got}, drawn at ${w}`);
    }
    const script = path.resolve(outDir, "from_the_page.drape");
    const said = run(["sketch", saved, "-o", script]);
    check(said.includes("(" + caseName + ":"), `drape sketch read it as something else: ${said}`);
    run(["fmt", "--check", script]);
    run(["check", script]);
    console.log(`sketch browser test: ok (${caseName}, ${kinds.join(" ")}) in ${((Date.now() - t0) / 1000).toFixed(1)} s`);
  } finally {
    await browser.close();
  }
})().catch(e => fail(e.stack || String(e)));
