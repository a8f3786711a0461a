// Keyboard shortcuts (shown in the "Keyboard" panel). Ignored while typing in a field.

const MANEUVER_KEYS = {
  KeyW: 'forward', ArrowUp: 'forward',
  KeyS: 'backward', ArrowDown: 'backward',
  KeyA: 'left', ArrowLeft: 'left',
  KeyD: 'right', ArrowRight: 'right',
  KeyR: 'up', PageUp: 'up',
  KeyF: 'down', PageDown: 'down',
  KeyQ: 'yaw_left',
  KeyE: 'yaw_right',
  KeyH: 'hover',
};

const CAMERA_KEYS = { Digit1: 'chase', Digit2: 'front', Digit3: 'side', Digit4: 'top', Digit5: 'orbit' };

function typing(target) {
  if (!target || !target.tagName) return false;
  const tag = target.tagName;
  return tag === 'INPUT' || tag === 'SELECT' || tag === 'TEXTAREA' || target.isContentEditable;
}

/**
 * @param {{maneuver: (name: string) => void, togglePause: () => void, step: () => void,
 *          togglePlots: () => void, camera: (name: string) => void}} actions
 */
export function installShortcuts(actions) {
  window.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey || typing(e.target)) return;
    if (e.repeat && e.code !== 'Period') {
      // holding a key does not flood the server with maneuvers
      if (MANEUVER_KEYS[e.code] || e.code === 'Space') e.preventDefault();
      return;
    }
    let handled = true;
    if (MANEUVER_KEYS[e.code]) actions.maneuver(MANEUVER_KEYS[e.code]);
    else if (CAMERA_KEYS[e.code]) actions.camera(CAMERA_KEYS[e.code]);
    else if (e.code === 'Space') actions.togglePause();
    else if (e.code === 'Period') actions.step();
    else if (e.code === 'KeyP') actions.togglePlots();
    else handled = false;
    if (handled) e.preventDefault();
  });
  // Space on a focused button would also click it (on keyup): the shortcut already acted
  window.addEventListener('keyup', (e) => {
    if (e.code === 'Space' && e.target && e.target.tagName === 'BUTTON') e.preventDefault();
  });
}
