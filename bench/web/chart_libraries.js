#!/usr/bin/env node
// The chart library of the report pages, chosen by measurement: each candidate inlined into one
// page that draws a 100 000-point time history (a decaying oscillation like an endpoint
// deflection) and, where the library has one, a 41 x 41 heat map; the page's size and the time
// from navigation to the drawn figure in headless Chromium (median of 5 loads).
//   node bench/web/chart_libraries.js [CHROMIUM]
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const { launch } = require('../../tests/browser/browser.js');

const root = path.join(__dirname, '..', '..', 'node_modules');
const N = 100000;
const data = `const N=${N};const t=new Float64Array(N),y=new Float64Array(N);
for(let i=0;i<N;i++){t[i]=i*1e-3;y[i]=0.08*Math.exp(-t[i]/8)*Math.sin(2*Math.PI*2.1*t[i]);}`;
const grid = `const G=41,cells=[];for(let i=0;i<G;i++)for(let j=0;j<G;j++)cells.push([i,j,1+Math.hypot(i-20,j-20)]);`;
const candidates = {
  uPlot: {
    lib: 'uplot/dist/uPlot.iife.min.js',
    css: 'uplot/dist/uPlot.min.css',
    line: `new uPlot({width:1200,height:400,series:[{},{stroke:'#1f77b4'}]},[Array.from(t),Array.from(y)],document.getElementById('a'));done();`,
    heat: null,
  },
  ECharts: {
    lib: 'echarts/dist/echarts.min.js',
    line: `const c=echarts.init(document.getElementById('a'),null,{renderer:'canvas'});
const xy=new Array(N);for(let i=0;i<N;i++)xy[i]=[t[i],y[i]];
c.on('finished',()=>{if(!window.__d){window.__d=1;heat();}});
c.setOption({animation:false,xAxis:{type:'value'},yAxis:{type:'value'},dataZoom:[{type:'inside'},{type:'slider'}],tooltip:{trigger:'axis'},
series:[{type:'line',data:xy,showSymbol:false,sampling:'lttb',large:true}]});`,
    heat: `const h=echarts.init(document.getElementById('b'));h.on('finished',()=>done());
h.setOption({animation:false,xAxis:{type:'category'},yAxis:{type:'category'},visualMap:{min:1,max:30,calculable:true},series:[{type:'heatmap',data:cells}]});`,
  },
  'plotly.js-dist-min': {
    lib: 'plotly.js-dist-min/plotly.min.js',
    line: `Plotly.newPlot('a',[{x:t,y:y,type:'scattergl',mode:'lines'}],{width:1200,height:400}).then(heat);`,
    heat: `const z=[];for(let i=0;i<G;i++){z.push([]);for(let j=0;j<G;j++)z[i].push(cells[i*G+j][2]);}
Plotly.newPlot('b',[{z:z,type:'heatmap',colorscale:'Viridis'}],{width:600,height:500}).then(done);`,
  },
};

function page(c) {
  const lib = fs.readFileSync(path.join(root, c.lib), 'utf8');
  const css = c.css ? `<style>${fs.readFileSync(path.join(root, c.css), 'utf8')}</style>` : '';
  return `<!DOCTYPE html><html><head><meta charset="utf-8">${css}<script>${lib}</script></head><body>
<div id="a" style="width:1200px;height:400px"></div><div id="b" style="width:600px;height:500px"></div>
<script>${data}${grid}function done(){window.__drawn=performance.now();}
${c.heat ? `function heat(){${c.heat}}` : 'function heat(){done();}'}
${c.line}</script></body></html>`;
}

(async () => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'chart-bench-'));
  const browser = await launch(process.argv[2]);
  const rows = [];
  for (const [name, c] of Object.entries(candidates)) {
    const file = path.join(dir, name.replace(/[^A-Za-z]/g, '') + '.html');
    fs.writeFileSync(file, page(c));
    const times = [];
    for (let k = 0; k < 5; ++k) {
      const p = await browser.newPage();
      await p.setViewport({ width: 1280, height: 1000 });
      await p.goto('file://' + file);
      await p.waitForFunction('window.__drawn !== undefined', { timeout: 30000 });
      times.push(await p.evaluate('window.__drawn'));
      await p.close();
    }
    times.sort((a, b) => a - b);
    rows.push({ name, lib_kB: fs.statSync(path.join(root, c.lib)).size / 1e3, ms: times[2], heat: !!c.heat });
  }
  await browser.close();
  fs.rmSync(dir, { recursive: true, force: true });
  console.log('| library | minified size [kB] | open + draw 100 000 points' + ' (+ 41 x 41 heat map) [ms, median of 5] | heat map |');
  console.log('|---|---|---|---|');
  for (const r of rows) console.log(`| ${r.name} | ${r.lib_kB.toFixed(0)} | ${r.ms.toFixed(0)} | ${r.heat ? 'built in' : 'none (hand-drawn canvas)'} |`);
})().catch((e) => { console.error(e); process.exit(1); });
