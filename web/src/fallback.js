// Stand-in for the report bundle when Tendril was built without node: the tables, events and
// scenario of the page are complete; the 3-D replay and interactive plots are not there.
(function () {
  var note = 'This copy of Tendril was built without node/npm, so the 3-D replay and the ' +
    'interactive plots are not in this page. The figures/ folder beside it has the plots as SVG.';
  ['viewer', 'plots'].forEach(function (id) {
    var box = document.getElementById(id);
    if (!box) return;
    var p = document.createElement('p');
    p.className = 'viewer-message';
    p.textContent = note;
    box.appendChild(p);
  });
  window.tendrilReport = { ready: true, fallback: true };
})();
