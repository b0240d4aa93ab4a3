// The study's page: size the text to the window, point the terminal at this server's own
// websocket (wss behind a TLS proxy), wait for the local font, then start textual-serve's
// terminal and give it the keyboard (keys work without a click first).
(function () {
  "use strict";
  const COLUMNS = 90; // cells across that the chosen font size aims for
  const ROWS = 28; // cells down
  const terminal = document.getElementById("terminal");

  function fontSize() {
    const asked = parseInt(terminal.dataset.fontSize || "0", 10);
    if (asked > 0) {
      return asked;
    }
    // Roboto Mono: a cell is about 0.6 em wide and 1.2 em high.
    const across = window.innerWidth / (COLUMNS * 0.6);
    const down = window.innerHeight / (ROWS * 1.2);
    return Math.max(14, Math.min(32, Math.floor(Math.min(across, down))));
  }

  function focusTerminal() {
    const input = document.querySelector(".xterm-helper-textarea");
    if (input && document.activeElement !== input) {
      input.focus();
    }
  }

  terminal.dataset.fontSize = String(fontSize());
  const scheme = window.location.protocol === "https:" ? "wss:" : "ws:";
  terminal.dataset.sessionWebsocketUrl = scheme + "//" + window.location.host + "/ws";

  const start = window.onload; // set by textual.js: builds the terminal, opens the websocket
  window.onload = null;
  window.addEventListener("load", function (event) {
    const ready = document.fonts ? document.fonts.load("16px 'Roboto Mono'") : Promise.resolve();
    ready
      .catch(function () {})
      .then(function () {
        if (start) {
          start(event);
        }
        // The terminal takes the keyboard once its websocket is open (textual.js marks the
        // body "-loaded"; a focus sent earlier would find the socket still connecting), and
        // keeps it: after a click anywhere, or coming back to the tab.
        document.addEventListener("pointerup", focusTerminal);
        window.addEventListener("focus", focusTerminal);
        const watch = new MutationObserver(focusTerminal);
        watch.observe(document.body, { attributes: true, attributeFilter: ["class"] });
      });
  });
})();
