// The patient screen's link in a module worker (see link_host.js).
import { createLinkHost } from './link_host.js';

const host = createLinkHost((m) => self.postMessage(m));
self.onmessage = (e) => host(e.data);
