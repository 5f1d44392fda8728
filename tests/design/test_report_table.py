"""The design report's tables as a reader meets them: one HTML row per operating point,
headers in words with units, and no "-0" for a value that rounds to zero."""

import re

from ams.design import report


def _rows(n):
    keys = {k for _, cols in report.TABLES for k, _ in cols}
    return [{k: (i if k == "point" else -1e-9 * (i + 1)) for k in keys} for i in range(n)]


def test_one_row_per_point_and_headers_in_words():
    rows = _rows(5)
    for _, columns in report.TABLES:
        html = report.table_html(rows, columns)
        assert html.count("<tr>") == 1 + len(rows)
        head = re.search(r"<thead>(.*)</thead>", html).group(1)
        assert head.count("<th>") == len(columns)
        assert not re.search(r"[a-z]+_[a-z_]*(Nm|J|rad|s)\b", head)  # no none_rms_Nm
        for row in re.findall(r"<tbody>(.*)</tbody>", html)[0].split("</tr>")[:-1]:
            assert row.count("<td>") == len(columns)
        assert "-0<" not in html


def test_the_page_keeps_every_table_apart_from_the_text():
    rows = _rows(3)
    lines = ["# t", "", "- a", "- b", "## Operating points"]
    for title, columns in report.TABLES:
        lines += [f"### {title}", report.table_html(rows, columns)]
    page = report.html_page(lines)
    assert page.count("<table>") == len(report.TABLES)
    assert page.count("<ul>") == 1 and "<main>" in page
