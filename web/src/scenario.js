// Light YAML colouring of the scenario text: comments, keys, numbers, strings.

function esc(s) {
  return s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;');
}

function value_html(v) {
  const m = /^(\s*)(.*?)(\s*)(#.*)?$/.exec(v);
  if (!m) return esc(v);
  const [, lead, body, gap, comment] = m;
  let b = esc(body);
  if (/^-?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/.test(body) || /^(true|false|null|~)$/.test(body)) {
    b = `<span class="y-num">${b}</span>`;
  } else if (/^(['"]).*\1$/.test(body)) {
    b = `<span class="y-str">${b}</span>`;
  }
  return esc(lead) + b + esc(gap) + (comment ? `<span class="y-com">${esc(comment)}</span>` : '');
}

export function highlight_yaml(code) {
  const lines = code.textContent.split('\n').map((line) => {
    if (/^\s*#/.test(line)) return `<span class="y-com">${esc(line)}</span>`;
    const m = /^(\s*(?:-\s+)?)([^\s:#'"][^:#]*?)(:)(\s.*|)$/.exec(line);
    if (m) return `${esc(m[1])}<span class="y-key">${esc(m[2])}</span>${m[3]}${value_html(m[4])}`;
    const item = /^(\s*-\s+)(.*)$/.exec(line);
    if (item) return esc(item[1]) + value_html(item[2]);
    return esc(line);
  });
  code.innerHTML = lines.join('\n');
}
