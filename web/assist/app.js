// The t4t assist phone page: no build step, no library, nothing from the network but this server.
'use strict';
(() => {
  const TOKEN = new URLSearchParams(location.search).get('token') || '';
  const $ = (id) => document.getElementById(id);
  const q = (params) => '?' + new URLSearchParams({ token: TOKEN, ...params }).toString();
  // what the browser test reads: every SSE event with its arrival time, the frames shown
  const record = (window.t4t = { events: [], frames: 0, seq: 0, errors: [] });

  let walkableThreshold = 0.4;
  let maxEvents = 200;

  async function api(path, body) {
    const r = await fetch(path, {
      method: body === undefined ? 'GET' : 'POST',
      headers: { 'X-T4T-Token': TOKEN, 'Content-Type': 'application/json' },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    let j = {};
    try { j = await r.json(); } catch (e) { /* empty body */ }
    return { ok: r.ok, status: r.status, json: j };
  }

  // ---- controls
  async function send(command) {
    const out = $('command-result');
    out.textContent = 'Sending ' + command + '…';
    try {
      const r = await api('api/command', { command });
      out.textContent = r.ok ? 'Sent: ' + command : 'Refused: ' + (r.json.error || r.status);
    } catch (e) {
      out.textContent = 'Not sent (no connection): ' + command;
    }
  }
  document.querySelectorAll('button[data-command]').forEach((b) =>
    b.addEventListener('click', () => send(b.dataset.command)));
  $('search-go').addEventListener('click', () => {
    const c = $('search-class').value;
    if (c) send('search ' + c);
  });

  // ---- live view: long-polled JPEGs, the next asked for once one is shown (never faster than the camera)
  const img = $('view');
  let seq = 0;
  let shownUrl = null;
  const viewParams = () => ({
    view: $('view-mode').value, head: $('head').value, opacity: $('opacity').value,
  });
  function setThirds(text) {
    const spans = document.querySelectorAll('#thirds .third');
    const values = (text || '').split(',').map(Number);
    spans.forEach((el, i) => {
      const v = values[i];
      el.classList.toggle('walkable', v > walkableThreshold);
      el.firstElementChild.textContent = Number.isFinite(v) ? v.toFixed(2) : '';
    });
  }
  async function frames() {
    for (;;) {
      try {
        const r = await fetch('frame.jpg' + q({ after: seq, ...viewParams() }));
        if (r.status === 200) {
          const s = Number(r.headers.get('X-Frame-Seq'));
          const blob = await r.blob();
          const url = URL.createObjectURL(blob);
          img.src = url;
          if (shownUrl) URL.revokeObjectURL(shownUrl);
          shownUrl = url;
          seq = s;
          record.frames += 1;
          record.seq = s;
          img.alt = 'Camera view, frame ' + r.headers.get('X-Frame-Index');
          $('fig-seq').textContent = r.headers.get('X-Frame-Index');
          setThirds(r.headers.get('X-Walkable'));
        } else if (r.status !== 204) {
          record.errors.push('frame ' + r.status);
          await new Promise((ok) => setTimeout(ok, 1000));
        }
      } catch (e) {
        await new Promise((ok) => setTimeout(ok, 1000));
      }
    }
  }
  const refreshNow = () => { if (seq > 0) seq -= 1; };  // the same frame again with the new options
  ['view-mode', 'head'].forEach((id) => $(id).addEventListener('change', refreshNow));
  $('opacity').addEventListener('input', (e) => e.target.setAttribute('aria-valuetext', e.target.value + ' percent'));
  $('opacity').addEventListener('change', refreshNow);
  const syncThirds = () => { $('thirds').hidden = !$('show-thirds').checked || $('view-mode').value !== 'overlay'; };
  $('show-thirds').addEventListener('change', syncThirds);
  $('view-mode').addEventListener('change', syncThirds);
  $('fullscreen').addEventListener('click', () => {
    const box = $('live');
    if (document.fullscreenElement) document.exitFullscreen();
    else if (box.requestFullscreen) box.requestFullscreen().catch(() => {});
  });

  // ---- events
  function describe(kind, d) {
    switch (kind) {
      case 'message': return `said (${d.function}, ${d.channel}): ${d.text}`;
      case 'command': return d.refused ? `command ${d.command} from ${d.source} refused: ${d.refused}`
                                       : `command ${d.command} from ${d.source}`;
      case 'prompt': return `prompt from ${d.source}: ${d.prompt}`;
      case 'fault': return `fault ${d.fault} ${d.state || ''} ${d.detail || ''}`.trim();
      case 'delivery': return `${d.delivery}: ${d.key} ${d.text || ''}`.trim();
      case 'session': return 'session started: ' + ((d.session && d.session.describe) || '');
      case 'summary': return 'run ended';
      default: return JSON.stringify(d);
    }
  }
  function addEvent(kind, d) {
    const li = document.createElement('li');
    li.className = 'ev ev-' + kind;
    const t = typeof d.t === 'number' ? d.t.toFixed(1) + ' s ' : '';
    li.textContent = t + describe(kind, d);
    const list = $('events');
    list.insertBefore(li, list.firstChild);
    while (list.children.length > maxEvents) list.removeChild(list.lastChild);
  }
  function showStats(s) {
    const f = (v, unit) => (typeof v === 'number' ? v.toFixed(v < 10 ? 1 : 0) + (unit || '') : '–');
    $('fig-fps').textContent = f(s.fps);
    $('fig-lat50').textContent = f(s.latency_median_ms, ' ms');
    $('fig-lat95').textContent = f(s.latency_p95_ms, ' ms');
    $('fig-dropped').textContent = s.frames_dropped ?? '–';
    $('fig-frames').textContent = s.frames ?? '–';
    if (s.last_message) setMessage(s.last_message);
    if (typeof s.muted === 'boolean') $('muted-badge').hidden = !s.muted;
  }
  function setMessage(text) {
    if ($('last-message').textContent !== text) $('last-message').textContent = text;
    $('view-message').textContent = text;
  }
  function showSettings(j) {
    const s = j.settings || {};
    walkableThreshold = Number(s['thresholds.walkable'] ?? walkableThreshold);
    $('muted-badge').hidden = !s.mute;
    document.querySelectorAll('#settings-form input[name]').forEach((input) => {
      if (document.activeElement !== input && s[input.name] !== undefined) input.value = s[input.name];
    });
  }
  function events() {
    const es = new EventSource('events' + q({}));
    es.onopen = () => { $('connection').textContent = 'Connected'; };
    es.onerror = () => { $('connection').textContent = 'Connection lost; retrying…'; };
    for (const kind of ['message', 'command', 'prompt', 'fault', 'delivery', 'session', 'summary', 'other']) {
      es.addEventListener(kind, (e) => {
        let d;
        try { d = JSON.parse(e.data); } catch (err) { return; }
        record.events.push({ kind, id: Number(e.lastEventId), arrived_ms: Date.now(), data: d });
        if (kind === 'message') setMessage(d.text);
        if (kind === 'command' && !d.refused && (d.command === 'mute' || d.command === 'unmute'))
          $('muted-badge').hidden = d.command !== 'mute';
        if (kind === 'summary') $('connection').textContent = 'The run has ended';
        if (kind === 'delivery' && !$('show-deliveries').checked) return;
        addEvent(kind, d);
      });
    }
    es.addEventListener('stats', (e) => { try { showStats(JSON.parse(e.data)); } catch (err) { /* skip */ } });
    es.addEventListener('settings', (e) => { try { showSettings(JSON.parse(e.data)); } catch (err) { /* skip */ } });
    es.addEventListener('gap', (e) => addEvent('other', { gap: JSON.parse(e.data).missed + ' events missed' }));
  }

  // ---- settings
  $('settings-form').addEventListener('submit', async (e) => {
    e.preventDefault();
    const body = {};
    document.querySelectorAll('#settings-form input[name]').forEach((input) => {
      if (input.value !== '') body[input.name] = Number.isFinite(Number(input.value)) ? Number(input.value) : input.value;
    });
    const out = $('settings-result');
    const r = await api('api/settings', body).catch(() => ({ ok: false, json: { error: 'no connection' } }));
    out.textContent = r.ok ? 'Settings sent; they take effect at the next frame.' : 'Refused: ' + (r.json.error || r.status);
  });

  // ---- start
  (async () => {
    const r = await api('api/state');
    if (!r.ok) {
      $('connection').textContent = 'Refused: ' + (r.json.error || r.status);
      return;
    }
    const sel = $('search-class');
    for (const name of r.json.objects || []) {
      const o = document.createElement('option');
      o.value = o.textContent = name;
      sel.appendChild(o);
    }
    showSettings(r.json.settings || {});
    if (r.json.stats) showStats(r.json.stats);
    syncThirds();
    events();
    frames();
  })();
})();
