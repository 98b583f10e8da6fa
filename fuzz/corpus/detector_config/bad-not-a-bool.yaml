close_edge_gaps: maybe
