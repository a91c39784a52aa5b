// Drives the cockpit page of a running session in Debian's Chromium (headless) with
// Playwright, as a person at a browser would: opens the page, reads the numbers it shows
// (elements with stable ids), presses keys on the page, reads again, saves a screenshot.
// Prints one JSON object on stdout; node/cli/tests/cockpit_browser.rs checks it against the
// session's recording.
//
//   node tests/browser/cockpit.mjs URL SCREENSHOT.png
//
// Playwright never downloads a browser here: it launches /usr/bin/chromium.
import { chromium } from 'playwright-core';

const [url, screenshot] = process.argv.slice(2);
if (!url || !screenshot) {
  console.error('usage: node cockpit.mjs URL SCREENSHOT.png');
  process.exit(2);
}

const IDS = ['step', 'time-s', 'roll-deg', 'pitch-deg', 'heading-deg', 'airspeed-m-s', 'altitude-m', 'vertical-speed-m-s',
  'pilot-throttle', 'pilot-pitch'];
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  headless: true,
  // Root in a container: Chromium's sandbox needs user namespaces it may not have.
  args: ['--no-sandbox', '--disable-gpu'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(url);
  // A frame with a state has come when #step holds a number.
  await page.waitForFunction(() => /^\d+$/.test(document.getElementById('step').textContent), null, { timeout: 30000 });
  const read = () => page.evaluate((ids) => {
    const o = {};
    for (const id of ids) o[id] = document.getElementById(id).textContent;
    o.link = document.getElementById('link').textContent;
    o.effectors = document.querySelectorAll('#effectors .eff').length;
    o.processes = document.getElementById('processes').rows.length;
    o.laws = document.getElementById('laws').textContent;
    return o;
  }, IDS);
  const samples = async (n, ms, tag) => {
    const out = [];
    for (let i = 0; i < n; i++) {
      out.push({ tag, wall_ms: Date.now(), ...(await read()) });
      await sleep(ms);
    }
    return out;
  };
  const before = await samples(8, 150, 'before');
  // The vertical lever up, four presses (R), on the page: the bridge's PilotInput throttle
  // goes from 0.5 to 0.7 and the VRC law climbs.
  const keysAt = Date.now();
  for (let i = 0; i < 4; i++) {
    await page.keyboard.press('r');
    await sleep(60);
  }
  await page.waitForFunction(() => Number(document.getElementById('pilot-throttle').textContent) > 0.65, null, { timeout: 10000 });
  await sleep(2500);
  const after = await samples(8, 150, 'after');
  await page.screenshot({ path: screenshot });
  const foreign = requests.filter((u) => !u.startsWith(new URL(url).origin));
  console.log(JSON.stringify({ keys_at_ms: keysAt, samples: before.concat(after), errors, foreign_requests: foreign }));
} finally {
  await browser.close();
}
