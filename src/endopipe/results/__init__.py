"""What a tree of runs becomes: the collected summary tables, the validation against the
paper's numbers and the experimental curves, the study tables, the pictures and the HTML report.
"""
