// validate's index.html: the verdict filter of the comparisons table. The
// ticked verdicts are also read from and written to the page's address
// ("#show=FAILURE,ERROR"), so that a link opens the page filtered. Each
// filtered row gets hidden; the table records what it shows in
// data-shown="n" and <html> its height in data-page-height (headless tests
// read them). Embedded at build time.
(function () {
  var boxes = document.querySelectorAll('#filter input[type=checkbox]');
  var rows = document.querySelectorAll('tr[data-verdict]');
  var table = document.getElementById('comparisons');
  function ticked() {
    var on = {};
    boxes.forEach(function (b) { if (b.checked) on[b.value] = true; });
    return on;
  }
  function apply() {
    var on = ticked(), shown = 0;
    rows.forEach(function (r) {
      var show = on[r.dataset.verdict] === true;
      r.hidden = !show;
      if (show && r.classList.contains('cmp')) shown += 1;
    });
    if (table) table.dataset.shown = String(shown);
  }
  function fromAddress() {
    var m = /show=([A-Z,]*)/.exec(window.location.hash);
    if (!m) return;
    var wanted = m[1].split(',');
    boxes.forEach(function (b) { b.checked = wanted.indexOf(b.value) >= 0; });
  }
  boxes.forEach(function (b) {
    b.addEventListener('change', function () {
      var on = [];
      boxes.forEach(function (x) { if (x.checked) on.push(x.value); });
      window.history.replaceState(null, '', '#show=' + on.join(','));
      apply();
    });
  });
  var only = document.getElementById('only-problems');
  if (only) {
    only.addEventListener('click', function () {
      boxes.forEach(function (b) { b.checked = b.value === 'FAILURE' || b.value === 'ERROR'; });
      window.history.replaceState(null, '', '#show=FAILURE,ERROR');
      apply();
    });
  }
  fromAddress();
  apply();
  // For headless layout tests: how tall the page is as laid out.
  document.documentElement.dataset.pageHeight = String(document.documentElement.scrollHeight);
})();
