// Shared by the station's node tests: their command-line flags, and Debian's chromium, headless,
// through playwright-core (the browser tests).
import { mkdtempSync, rmSync } from "node:fs";
import { join } from "node:path";
import { tmpdir } from "node:os";
import { createRequire } from "node:module";

export const require = createRequire(new URL("../../ocu/package.json", import.meta.url));

// "--name value" pairs as an object; a flag with no value after it is "true".
export function parseArgs(argv = process.argv.slice(2)) {
  return Object.fromEntries(
    argv.reduce((pairs, a, i, all) => {
      if (a.startsWith("--")) pairs.push([a.slice(2), all[i + 1] && !all[i + 1].startsWith("--") ? all[i + 1] : "true"]);
      return pairs;
    }, []),
  );
}

// A headless chromium with a profile of its own; page errors go to `problems`. close() ends it and
// removes the profile.
export async function launchPage(problems) {
  const { chromium } = require("playwright-core");
  const profile = mkdtempSync(join(tmpdir(), "traverse-ocu-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    viewport: { width: 1500, height: 1120 },
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  const page = context.pages()[0] ?? (await context.newPage());
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  const close = async () => {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { page, close };
}
