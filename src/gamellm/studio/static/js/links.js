// Run paths in the page's address (#/runs/PATH, #/tune/PATH): every component of PATH is
// percent-encoded on the way in and decoded on the way out, so that folder names with %, #, ?,
// spaces or any non-ASCII letter go there and back unchanged. A hand-typed address that does not
// decode is taken literally (the server then answers "not found"), never thrown.

export function runHash(page, path) {
  const encoded = String(path || '')
    .split('/')
    .map((part) => encodeURIComponent(part))
    .join('/');
  return encoded ? `#/${page}/${encoded}` : `#/${page}`;
}

function decodePart(part) {
  try {
    return decodeURIComponent(part);
  } catch (error) {
    return part; // e.g. a bare "%" typed by hand: URIError, kept as it is
  }
}

// {page, path} of an address fragment ("#/runs/rate%2050%25" -> runs, "rate 50%").
export function parseHash(hash) {
  const [page, ...rest] = String(hash || '').replace(/^#\/?/, '').split('/');
  return { page: decodePart(page), path: rest.map(decodePart).join('/') };
}
