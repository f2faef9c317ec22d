// pullup-jsb view: draws the page's plotly figures and wires the selection panel. Selecting a
// record (the list, or a click on a point whose customdata is a record key) fills the panel
// and replays the record's trajectory on the traces named by the page's updates.
(function () {
  "use strict";
  const read = (id) => JSON.parse(document.getElementById(id).textContent);
  const figures = read("figures");
  const config = read("plot-config");
  const data = read("view-data");
  const byId = (id) => document.getElementById(id);

  function select(key) {
    const record = data.records[key];
    if (!record) return;
    const pick = byId("pick");
    if ([...pick.options].some((o) => o.value === key)) pick.value = key;
    byId("sel-title").textContent = record.title;
    byId("sel-note").textContent = record.note;
    const body = byId("sel-rows").tBodies[0];
    body.replaceChildren(...record.rows.map(([name, value]) => {
      const row = body.insertRow();
      row.insertCell().textContent = name;
      row.insertCell().textContent = value;
      return row;
    }));
    byId("sel-json-box").hidden = !record.json;
    byId("sel-json").textContent = record.json;
    byId("sel-json-name").textContent = record.jsonName;
    const link = byId("sel-download");
    link.download = record.jsonName;
    link.href = "data:application/json;charset=utf-8," + encodeURIComponent(record.json + "\n");
    byId("sel-command").textContent = record.command;
    const series = record.series === null ? null : data.series[record.series];
    const updates = data.updates.map((u) => {
      const div = byId(u.figure);
      const x = u.y.map(() => (series ? series[u.x] : []));
      const column = (c) => (series && series[c] ? series[c] : []);
      const patch = { x: x, y: u.y.map(column) };
      if (u.z.length) patch.z = u.z.map(column);
      if (u.color.length) patch["line.color"] = u.color.map(column);
      const drawn = Plotly.restyle(div, patch, u.traces);
      if (!u.shapes) return drawn;
      return drawn.then(() => Plotly.relayout(div, { shapes: series ? series.shapes : [] }));
    });
    Promise.all(updates).then(() => { document.body.dataset.selected = key; });
  }

  const drawn = Object.entries(figures).map(([id, fig]) =>
    Plotly.newPlot(byId(id), fig.data, fig.layout, config));
  Promise.all(drawn).then(() => {
    if (data.records) {
      byId("pick").addEventListener("change", (event) => select(event.target.value));
      for (const id of data.pickFrom) {
        byId(id).on("plotly_click", (event) => {
          const point = event.points && event.points[0];
          if (point && point.customdata !== undefined) select(String(point.customdata));
        });
      }
      if (data.initial !== null) select(data.initial);
    }
    document.body.dataset.ready = "1";
  });
})();
