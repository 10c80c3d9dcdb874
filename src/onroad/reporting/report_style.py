"""The campaign report's style sheet (embedded in the page head: no external files)."""

REPORT_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0;color:#222;
background:#fafafa}
header{background:#1f3b57;color:#fff;padding:18px 28px}
header h1{margin:0 0 4px 0;font-size:24px}
header p{margin:2px 0;color:#d8e2ec;font-size:14px}
.layout{display:flex;align-items:flex-start}
nav.toc{position:sticky;top:0;max-height:100vh;overflow-y:auto;min-width:230px;max-width:260px;
padding:16px 12px;background:#fff;border-right:1px solid #ddd;font-size:13px}
nav.toc ol{padding-left:18px;margin:4px 0}
nav.toc a{color:#1f3b57;text-decoration:none}
nav.toc a:hover{text-decoration:underline}
main{flex:1;min-width:0;padding:8px 28px 40px 28px}
section.report-section{background:#fff;border:1px solid #e3e3e3;border-radius:6px;
padding:12px 20px;margin:18px 0}
section h2{margin-top:6px;color:#1f3b57}
section h3{margin:22px 0 6px 0;color:#333;border-bottom:1px solid #eee;padding-bottom:3px}
h4{margin:14px 0 4px 0;font-size:14px;color:#444}
p.intro{color:#444;font-size:14px;max-width:70em}
p.note{background:#fff6e0;border-left:4px solid #f0a500;padding:6px 10px;font-size:14px}
p.unavailable{background:#fdecea;border-left:4px solid #d62728;padding:8px 12px;font-size:15px}
.table-wrap{overflow-x:auto;margin:6px 0 12px 0}
table.data{border-collapse:collapse;font-size:13px}
table.data caption{caption-side:top;text-align:left;font-size:13px;color:#555;padding:3px 0}
table.data th{background:#f0f3f6;text-align:left;padding:4px 8px;border-bottom:2px solid #ccd}
table.data td{padding:3px 8px;border-bottom:1px solid #eee;white-space:nowrap}
table.data td.num{text-align:right;font-variant-numeric:tabular-nums}
span.ref{font-weight:600;color:#1f3b57}
.figure{overflow-x:auto;margin:4px 0 16px 0}
dl.headlines{display:grid;grid-template-columns:max-content auto;gap:3px 16px;font-size:14px}
dl.headlines dt{color:#555}dl.headlines dd{margin:0;font-weight:600}
pre{background:#f6f8fa;padding:8px;font-size:12px;overflow-x:auto}
p.more{font-size:12px;color:#777}
footer{color:#777;font-size:12px;padding:10px 28px 30px 28px}
"""
