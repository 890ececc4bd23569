// Where the page and the kiosk embed the 3D view (one place for both).

/** The 3D view's URL from /api/info: relayed through this server (behind the token) or on
 *  Viser's own port. A new URL each server start, so the iframe reconnects to the new one. */
export function view3dUrl(info) {
  const fresh = `?v=${info.server_instance}`;
  if (info.viser_path) return `${info.viser_path}${fresh}`;
  return `${location.protocol}//${location.hostname}:${info.viser_port}/${fresh}`;
}
