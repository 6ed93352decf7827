"""What the kessler benchmarks share: reading -log_view, printing the table."""
import re


def parse_log_view(path, events):
    """Total time of an ascii -log_view and, for each of `events` it lists, (count, time, ratio):
    the time is the maximum over ranks, the ratio max/min over ranks."""
    total, found = None, {}
    with open(path) as f:
        for line in f:
            m = re.match(r"Time \(sec\):\s+(\S+)", line)
            if m:
                total = float(m.group(1))
            m = re.match(r"(\w+)\s+(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s", line)
            if m and m.group(1) in events:
                found[m.group(1)] = (int(m.group(2)), float(m.group(4)), float(m.group(5)))
    return total, found


def emit(lines, markdown=None):
    """Print the table and, if asked, write it to the markdown file too."""
    text = "\n".join(lines)
    print(text)
    if markdown:
        with open(markdown, "w") as f:
            f.write(text + "\n")
