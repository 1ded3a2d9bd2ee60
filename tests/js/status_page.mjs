// The bridge's status page in a real browser: Debian's Chromium, headless,
// driven by playwright-core, at a phone's size. Run by
// tests/integration/bridge_stack_test.cpp.
//
//   node status_page.mjs URL --watch SERVICE [--seconds S] [--chromium PATH]
//
// Loads URL, waits until the page says it is live, prints one line
//   page {"estop": {...}, "services": [{host, name, verdict, state}], "width": W, "scroll_width": S}
// read back from the rendered page (not from status.json), then watches
// SERVICE's row and prints `verdict SERVICE V` each time what the page
// shows for it changes, for S seconds. Exit 1 if the page never went live.
import { chromium } from "playwright-core";
import { mkdtemp, rm } from "node:fs/promises";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [url, ...rest] = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = rest.indexOf(name);
  return i >= 0 ? rest[i + 1] : fallback;
};
const watchName = opt("--watch", "");
const seconds = Number(opt("--seconds", "30"));
const executablePath = opt("--chromium", "/usr/bin/chromium");

const profile = await mkdtemp(join(tmpdir(), "chassis-chromium-"));
let context;
try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath,
    headless: true,
    viewport: { width: 390, height: 844 },
    args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--no-first-run"],
  });
  const page = context.pages()[0] ?? (await context.newPage());
  await page.goto(url);
  await page.waitForFunction(() => document.getElementById("conn")?.textContent === "live" &&
                                   document.querySelectorAll("tr[data-service]").length > 0, null, { timeout: 20000 });
  const read = () => page.evaluate(() => {
    const e = document.getElementById("estop");
    const services = [...document.querySelectorAll("section.host")].flatMap((h) =>
      [...h.querySelectorAll("tr[data-service]")].map((tr) => ({
        host: h.dataset.host,
        name: tr.dataset.service,
        verdict: tr.querySelector(".verdict")?.textContent ?? "",
        state: tr.querySelector(".verdict + div")?.textContent ?? "",
      })));
    return {
      estop: { engaged: e.dataset.engaged, text: e.firstChild.textContent, by: document.getElementById("estop-by").textContent },
      services,
      width: window.innerWidth,
      scroll_width: document.documentElement.scrollWidth,
      conn: document.getElementById("conn").textContent,
    };
  });
  console.log("page " + JSON.stringify(await read()));
  let last = "";
  const until = Date.now() + seconds * 1000;
  while (watchName && Date.now() < until) {
    const st = await read();
    const row = st.services.find((s) => s.name === watchName);
    const v = row ? row.verdict : "(absent)";
    if (v !== last) {
      console.log(`verdict ${watchName} ${v} ${JSON.stringify({ state: row?.state, estop: st.estop, conn: st.conn })}`);
      last = v;
    }
    await page.waitForTimeout(250);
  }
} catch (e) {
  console.error(e.stack ?? e);
  process.exitCode = 1;
} finally {
  await context?.close();
  await rm(profile, { recursive: true, force: true });
}
