# a valid TF: the case is its options (.args)
0 0 0 0 0
255 1 1 1 1
