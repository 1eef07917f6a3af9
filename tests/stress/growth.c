#include "stress.h"
int stress_growth(const char *out_dir, bool quick) { (void)out_dir; (void)quick; return 0; }
