// The studio's one page: two views, chosen by the address's #fragment:
//   #/tune            the tuner          #/tune/RUN    a tuning run reopened in the tuner
//   #/runs            the run list       #/runs/RUN    one run in the inspector
// RUN is the run's path below --runs, each component percent-encoded (links.js).

import { parseHash } from './links.js';
import { initTuning, tuneRoute } from './tuning.js';
import { showList, showRun } from './runs.js';

function route() {
  const { page, path } = parseHash(window.location.hash);
  const runs = page === 'runs';
  document.getElementById('page-tune').hidden = runs;
  document.getElementById('page-runs').hidden = !runs;
  document.getElementById('nav-tune').classList.toggle('active', !runs);
  document.getElementById('nav-runs').classList.toggle('active', runs);
  if (runs) {
    if (path) showRun(path);
    else showList();
  } else {
    tuneRoute(path);
  }
}

async function start() {
  try {
    await initTuning();
  } catch (error) {
    const note = document.getElementById('server-note');
    note.textContent = `The studio could not start: ${error.message}`;
  }
  window.addEventListener('hashchange', route);
  route();
  document.body.dataset.ready = 'true';
}

start();
