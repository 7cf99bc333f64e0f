// Drives Debian's chromium (headless, through puppeteer-core) against a label.html written by
// `ironkit label`: checks that the page starts blind (an EMPTY mask, the detection overlay off),
// paints one stroke with the mouse, saves, and checks the downloaded PNG's pixels (decoded by the
// browser from a data URI, independently of the page's encoder) and its provenance text.
// Writes a screenshot of the page with the stroke.
//   node label_page.js LABEL_HTML DOWNLOAD_DIR SCREENSHOT.png RESULT.json [--from-detection]
// With --from-detection (a page written with `label --start-from-detection`) it only checks that
// the mask starts as the detection. Exit 0 when every check passed; prints one line per check.
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const puppeteer = require("puppeteer-core");

const [html, downloadDir, screenshot, resultFile, mode] = process.argv.slice(2);
const fromDetection = mode === "--from-detection";
if (!resultFile) {
  console.error("usage: node label_page.js LABEL_HTML DOWNLOAD_DIR SCREENSHOT.png RESULT.json");
  process.exit(2);
}
const chromium = process.env.CHROMIUM || "/usr/bin/chromium";
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok" : "FAIL"}: ${what}`);
  if (!ok) ++failures;
}

(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "ironkit-chromium-"));
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           `--user-data-dir=${profile}`],
  });
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1100, height: 800 });
    const requests = [];
    page.on("request", (r) => { if (!/^(file|data|blob):/.test(r.url())) requests.push(r.url()); });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    fs.mkdirSync(downloadDir, { recursive: true });
    const cdp = await page.createCDPSession();
    await cdp.send("Browser.setDownloadBehavior", { behavior: "allow", downloadPath: path.resolve(downloadDir) });

    await page.goto("file://" + path.resolve(html));
    await page.waitForFunction("window.ironkitLabel && window.ironkitLabel.ready", { timeout: 20000 });
    const cfg = await page.evaluate(() => window.ironkitLabel.config);
    const initial = await page.evaluate(() => window.ironkitLabel.mask.reduce((s, v) => s + (v ? 1 : 0), 0));
    const detected = await page.evaluate(() => window.ironkitLabel.detection.reduce((s, v) => s + (v ? 1 : 0), 0));
    check(detected > 0, `the scan has a detection to hide (${detected} px)`);
    const overlayOn = await page.$eval("#detection", (el) => el.checked);
    if (fromDetection) {
      check(initial === detected, `--start-from-detection: the mask starts as the detection (${initial} px)`);
      check(!overlayOn, "the detection overlay is off at start");
      console.log(failures ? `${failures} check(s) failed` : "all checks passed");
      await browser.close();
      fs.rmSync(profile, { recursive: true, force: true });
      process.exit(failures ? 1 : 0);
    }
    // Blind labelling (issue 23): the mask starts empty and the detection overlay is off.
    check(initial === 0, `the mask starts empty (${initial} px; the detection has ${detected})`);
    check(!overlayOn, "the detection overlay is off at start");
    check(cfg.start_from_detection === false, "the page says it starts empty");

    // Clear, set the brush to 3 px, paint a horizontal stroke across the middle of the grid.
    await page.click("#clear");
    await page.$eval("#size", (el) => { el.value = "3"; el.dispatchEvent(new Event("input")); });
    const box = await (await page.$("#view")).boundingBox();
    const row = Math.floor(cfg.rows / 2), c0 = Math.floor(cfg.cols * 0.3), c1 = Math.floor(cfg.cols * 0.7);
    const at = (c, r) => [box.x + (c + 0.5) * box.width / cfg.cols, box.y + (r + 0.5) * box.height / cfg.rows];
    await page.mouse.move(...at(c0, row));
    await page.mouse.down();
    for (let k = 1; k <= 20; ++k) await page.mouse.move(...at(c0 + (c1 - c0) * k / 20, row));
    await page.mouse.up();
    const painted = await page.evaluate(() => window.ironkitLabel.mask.reduce((s, v) => s + (v ? 1 : 0), 0));
    const expected = (c1 - c0 + 1) * 7;  // a 3 px brush covers rows row-3..row+3
    check(painted >= 0.85 * expected && painted <= 1.3 * expected, `stroke painted ${painted} px (about ${expected})`);

    // Undo brings back the cleared mask; paint again (redo by hand).
    await page.click("#undo");
    const afterUndo = await page.evaluate(() => window.ironkitLabel.mask.reduce((s, v) => s + (v ? 1 : 0), 0));
    check(afterUndo === 0, `undo removes the stroke (${afterUndo} px left)`);
    await page.mouse.move(...at(c0, row));
    await page.mouse.down();
    for (let k = 1; k <= 20; ++k) await page.mouse.move(...at(c0 + (c1 - c0) * k / 20, row));
    await page.mouse.up();
    // Zoom in and out; the screenshot shows the stroke (the detection overlay still off).
    await page.click("#zoomin");
    await page.click("#zoomout");
    await page.screenshot({ path: screenshot });
    check(!(await page.evaluate(() => window.ironkitLabel.detectionShown)), "the detection was never shown");

    // Save: a download of NAME.labels.png.
    const target = path.join(downloadDir, cfg.name + ".labels.png");
    if (fs.existsSync(target)) fs.unlinkSync(target);
    await page.click("#save");
    for (let t = 0; t < 100 && !fs.existsSync(target); ++t) await new Promise((r) => setTimeout(r, 100));
    check(fs.existsSync(target), `save downloaded ${target}`);
    // The file appears before the browser has finished writing it (seen under load: a
    // truncated PNG failed to decode): wait until its size holds still.
    for (let t = 0, last = -1; t < 50; ++t) {
      const size = fs.statSync(target).size;
      if (size > 0 && size === last) break;
      last = size;
      await new Promise((r) => setTimeout(r, 100));
    }
    const png = fs.readFileSync(target);
    // Decode it in the browser (an <img> from a data URI, not the page's encoder).
    const decoded = await page.evaluate(async (b64, w, h) => {
      const img = new Image();
      await new Promise((res, rej) => { img.onload = res; img.onerror = rej; img.src = "data:image/png;base64," + b64; });
      const c = document.createElement("canvas");
      c.width = img.width; c.height = img.height;
      const g = c.getContext("2d");
      g.drawImage(img, 0, 0);
      const d = g.getImageData(0, 0, img.width, img.height).data;
      const values = [];
      for (let i = 0; i < d.length; i += 4) values.push(d[i]);
      return { width: img.width, height: img.height, values };
    }, png.toString("base64"), cfg.cols, cfg.rows);
    check(decoded.width === cfg.cols && decoded.height === cfg.rows, `PNG is ${decoded.width}x${decoded.height} (grid ${cfg.cols}x${cfg.rows})`);
    const v = (c, r) => decoded.values[r * decoded.width + c];
    const binary = decoded.values.every((x) => x === 0 || x === 255);
    check(binary, "PNG pixels are 0 or 255");
    const ones = decoded.values.filter((x) => x === 255).length;
    check(ones === painted, `PNG has ${ones} labelled px, the page had ${painted}`);
    const mid = Math.floor((c0 + c1) / 2);
    check(v(mid, row) === 255 && v(mid, row - 3) === 255 && v(mid, row + 3) === 255, "stroke centre and its 3 px band are 255");
    check(v(mid, row - 6) === 0 && v(mid, row + 6) === 0 && v(c0 - 6, row) === 0 && v(c1 + 6, row) === 0,
          "6 px outside the stroke is 0");
    check(png[25] === 0 && png[24] === 8, "PNG colour type 0 (grey), 8 bit");
    const text = png.includes(Buffer.from("ironkit:label-start\0empty; detection overlay never shown"));
    check(text, "PNG text records the start: \"empty; detection overlay never shown\"");
    // Switching the overlay on is recorded too (and shows the detection's outline on the canvas).
    await page.click("#detection");
    const shown = await page.evaluate(() => [window.ironkitLabel.detectionShown, window.ironkitLabel.startText()]);
    check(shown[0] && shown[1] === "empty; detection overlay shown", `after switching the overlay on: "${shown[1]}"`);
    check(requests.length === 0, `no network request (${requests.length}: ${requests.slice(0, 3).join(", ")})`);
    check(errors.length === 0, `no page error (${errors.join("; ")})`);
    fs.writeFileSync(resultFile, JSON.stringify({ painted, row, c0, c1, brush: 3, cols: cfg.cols, rows: cfg.rows, name: cfg.name }));
  } finally {
    await browser.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  console.log(failures ? `${failures} check(s) failed` : "all checks passed");
  process.exit(failures ? 1 : 0);
})().catch((e) => {
  console.error("FAIL: " + (e && e.stack || e));
  process.exit(1);
});
