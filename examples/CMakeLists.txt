# examples built in-tree
