// A PDF report takes the server a few seconds (Chromium prints it): the link says so while it is
// made, then saves the file; a busy server (503) or an error is said under the link. The link's
// href stays the report's URL (it also works opened in a new tab).
import { serverLink } from './server_link.js';

/** Makes `link` (an <a href=… download=…>) fetch its PDF with progress shown on it. */
export function pdfWithProgress(link, status) {
  if (link.dataset.pdfProgress) return;
  link.dataset.pdfProgress = 'on';
  link.addEventListener('click', async (e) => {
    e.preventDefault();
    if (link.getAttribute('aria-busy') === 'true') return;
    const label = link.textContent;
    const started = performance.now();
    link.setAttribute('aria-busy', 'true');
    link.classList.add('busy');
    const tick = setInterval(() => { link.textContent = `Making the PDF… ${Math.round((performance.now() - started) / 1000)} s`; }, 500);
    link.textContent = 'Making the PDF…';
    status.hidden = true;
    try {
      let res;
      try {
        res = await fetch(link.href, { credentials: 'same-origin', cache: 'no-store' });
      } catch {
        serverLink.failed();
        throw new Error('the server did not answer');
      }
      serverLink.answered();
      if (!res.ok) {
        let message = `HTTP ${res.status}`;
        try { message = (await res.json()).error?.message || message; } catch { /* not JSON */ }
        const retry = res.headers.get('Retry-After');
        throw new Error(res.status === 503 && retry ? `${message} (try again in ${retry} s)` : message);
      }
      const blob = await res.blob();
      const url = URL.createObjectURL(blob);
      const save = document.createElement('a');
      save.href = url;
      save.download = link.getAttribute('download') || 'report.pdf';
      document.body.append(save);
      save.click();
      save.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10_000);
    } catch (err) {
      status.textContent = `The PDF could not be made: ${err.message}`;
      status.hidden = false;
    } finally {
      clearInterval(tick);
      link.textContent = label;
      link.removeAttribute('aria-busy');
      link.classList.remove('busy');
    }
  });
}
