// Installed first in <head> of every shadecheck page, so that it sees the
// errors of everything after it: data-errors="n" on <html> (script errors,
// images that failed, console.error/warn, listed in <pre id="errors">) and,
// once loaded, data-images-loaded="k/n". Embedded by compare/web/embed_web.cmake.
(function () {
  var count = 0, pending = [];
  function record(msg) {
    count += 1;
    document.documentElement.setAttribute('data-errors', String(count));
    var pre = document.getElementById('errors');
    if (pre) pre.textContent += msg + '\n'; else pending.push(msg);
  }
  window.onerror = function (msg, src, line) { record('error: ' + msg + ' at ' + src + ':' + line); };
  window.addEventListener('error', function (ev) {
    if (ev.target && ev.target.tagName === 'IMG') record('image failed to load: ' + ev.target.src);
  }, true);
  ['error', 'warn'].forEach(function (level) {
    var original = console[level];
    console[level] = function () {
      record('console.' + level + ': ' + Array.prototype.join.call(arguments, ' '));
      original.apply(console, arguments);
    };
  });
  document.documentElement.setAttribute('data-errors', '0');
  window.addEventListener('DOMContentLoaded', function () {
    var pre = document.getElementById('errors');
    pending.forEach(function (m) { pre.textContent += m + '\n'; });
  });
  window.addEventListener('load', function () {
    var imgs = document.images, ok = 0;
    for (var i = 0; i < imgs.length; i++) if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++;
    document.documentElement.setAttribute('data-images-loaded', ok + '/' + imgs.length);
  });
})();
