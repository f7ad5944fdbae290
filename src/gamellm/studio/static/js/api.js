// The studio's JSON API: one fetch wrapper; an error answer becomes an ApiError carrying the
// server's one-line message and the field it names.

export class ApiError extends Error {
  constructor(status, message, field = null, detail = null) {
    super(message);
    this.status = status;
    this.field = field;
    this.detail = detail || {};
  }
}

export function withQuery(path, params) {
  const query = new URLSearchParams();
  for (const [key, value] of Object.entries(params)) {
    if (value !== null && value !== undefined) query.set(key, String(value));
  }
  const text = query.toString();
  return text ? `${path}?${text}` : path;
}

export async function api(path, { method = 'GET', body, signal } = {}) {
  const options = { method, headers: { Accept: 'application/json' }, credentials: 'same-origin', signal };
  if (body !== undefined) {
    options.headers['Content-Type'] = 'application/json';
    options.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, options);
  } catch (error) {
    if (error && error.name === 'AbortError') throw error;
    throw new ApiError(0, 'the studio server cannot be reached (is it still running?)');
  }
  let data = null;
  try {
    data = await response.json();
  } catch (error) {
    data = null;
  }
  if (!response.ok) {
    const detail = data && typeof data.detail === 'object' && data.detail ? data.detail : {};
    const message = detail.message || `the server answered ${response.status}`;
    throw new ApiError(response.status, message, detail.field || null, detail);
  }
  return data;
}
