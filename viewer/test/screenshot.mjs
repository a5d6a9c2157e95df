// node screenshot.mjs PAGE.html OUT.png: a screenshot of a viewer page (for make gallery).
import { launch, openViewer } from './browser.mjs';
import { pathToFileURL } from 'node:url';
import { resolve } from 'node:path';

const [html, png] = process.argv.slice(2);
const browser = await launch({ width: 1400, height: 800 });
try {
  const { page, errors } = await openViewer(browser, pathToFileURL(resolve(html)).href);
  await page.screenshot({ path: png });
  if (errors.length) { console.error(errors.join('\n')); process.exitCode = 1; }
} finally {
  await browser.close();
}
