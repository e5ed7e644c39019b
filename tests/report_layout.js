// Injected into a copy of the report by tests/test_workflow.py: once the page has loaded, what a reader at this
// window width sees is written as JSON into a "pre" element (id ringsim-layout) that `chromium --dump-dom` prints.
window.addEventListener("load", () => {
  const scroller = (el) => {
    for (let a = el.parentElement; a; a = a.parentElement) {
      const o = getComputedStyle(a).overflowX;
      if (o === "auto" || o === "scroll") return a;
    }
    return null;
  };
  const tables = [...document.querySelectorAll("table")].map((t) => {
    const box = scroller(t) || t;
    return {
      id: t.id || t.className,
      boxRight: box.getBoundingClientRect().right,
      tableRight: t.getBoundingClientRect().right,
    };
  });
  const images = [...document.images].map((i) => ({ alt: i.alt, loaded: i.complete && i.naturalWidth > 0 }));
  const out = document.createElement("pre");
  out.id = "ringsim-layout";
  out.textContent = JSON.stringify({
    viewport: document.documentElement.clientWidth,
    pageWidth: document.documentElement.scrollWidth,
    tables,
    images,
  });
  document.body.appendChild(out);
});
