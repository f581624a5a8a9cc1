// The panel's JSON API (docs/cabin-panel.md): the session cookie goes along by itself
// (same origin); every POST carries the session's CSRF token.
let csrf = '';

export function setCsrf(token) { csrf = token || ''; }

async function call(method, path, body) {
  const init = { method, headers: {}, credentials: 'same-origin' };
  if (method === 'POST') {
    init.headers['Content-Type'] = 'application/json';
    init.headers['X-CSRF-Token'] = csrf;
    init.body = JSON.stringify(body || {});
  }
  const res = await fetch(path, init);
  let data = {};
  try { data = await res.json(); } catch { /* no body */ }
  return { status: res.status, data };
}

export const get = (path) => call('GET', path);
export const post = (path, body) => call('POST', path, body);

export async function login(user, password) {
  const r = await post('/login', { user, password });
  if (r.status === 200) setCsrf(r.data.csrf);
  return r;
}
