// compare's report: zoom (wheel, buttons) and pan (drag) shared by every
// view; the flip view swaps A and B on click, or while hovered when "hover" is
// ticked. Embedded by compare/web/embed_web.cmake.
(function () {
  var views = document.querySelectorAll('.view'), imgs = document.querySelectorAll('.view img');
  var W = Number(document.body.dataset.width), H = Number(document.body.dataset.height);
  var fit = Math.min(480 / W, 480 / H), zoom = fit, tx = 0, ty = 0, drag = null;
  function apply() {
    imgs.forEach(function (img) {
      img.style.transform = 'translate(' + tx + 'px,' + ty + 'px) scale(' + zoom + ')';
    });
    document.getElementById('zoom-level').textContent = (zoom * 100).toFixed(0) + '%';
  }
  function zoomAt(factor, cx, cy) {
    var z = Math.min(64, Math.max(fit / 4, zoom * factor));
    tx = cx - (cx - tx) * z / zoom; ty = cy - (cy - ty) * z / zoom; zoom = z; apply();
  }
  views.forEach(function (v) {
    v.style.width = Math.round(W * fit) + 'px';
    v.style.height = Math.round((H + Number(v.dataset.extra || 0)) * fit) + 'px';
    v.addEventListener('wheel', function (e) {
      e.preventDefault();
      var r = v.getBoundingClientRect();
      zoomAt(e.deltaY < 0 ? 1.25 : 0.8, e.clientX - r.left, e.clientY - r.top);
    }, { passive: false });
    v.addEventListener('mousedown', function (e) { drag = { x: e.clientX, y: e.clientY, moved: false }; });
  });
  window.addEventListener('mousemove', function (e) {
    if (!drag) return;
    tx += e.clientX - drag.x; ty += e.clientY - drag.y;
    if (Math.abs(e.clientX - drag.x) + Math.abs(e.clientY - drag.y) > 0) drag.moved = true;
    drag.x = e.clientX; drag.y = e.clientY; apply();
  });
  window.addEventListener('mouseup', function () { setTimeout(function () { drag = null; }, 0); });
  document.getElementById('zoom-in').onclick = function () { zoomAt(1.25, 0, 0); };
  document.getElementById('zoom-out').onclick = function () { zoomAt(0.8, 0, 0); };
  document.getElementById('zoom-reset').onclick = function () { zoom = fit; tx = ty = 0; apply(); };
  document.getElementById('zoom-pixel').onclick = function () { zoom = 1; tx = ty = 0; apply(); };
  var flipView = document.getElementById('view-flip'), flipImg = document.getElementById('flip-img');
  var label = document.getElementById('flip-label'), showingB = false;
  function show(b) { showingB = b; flipImg.src = b ? 'b.png' : 'a.png'; label.textContent = b ? 'B' : 'A'; }
  flipView.addEventListener('click', function () { if (!drag || !drag.moved) show(!showingB); });
  flipView.addEventListener('mouseenter', function () { if (document.getElementById('hover').checked) show(true); });
  flipView.addEventListener('mouseleave', function () { if (document.getElementById('hover').checked) show(false); });
  document.getElementById('map-select').onchange = function (e) {
    document.getElementById('map-img').src = e.target.value;
  };
  apply();
})();
