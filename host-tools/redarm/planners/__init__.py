"""The thesis's three planners (ch. 3-4): trajectory (layered graph, exact DP), static p2p (BFS on a
configuration graph), dynamic replanning around moving obstacles; plus shared collision,
path, execution (time, G-code, sending) and plotting pieces."""
