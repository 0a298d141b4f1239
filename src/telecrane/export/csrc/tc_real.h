/* tc_real.h - the working precision of the telecrane C sources.
 *
 * Default: double.  Build with -DTC_FLOAT for single precision (float32 PLCs and FPGAs): every
 * quantity, constant and <math.h> call of the crane model and the control laws is then float.
 * The public controller ABI (tc_<name>_step) keeps double x[10] / u[3] in both builds.
 * Part of telecrane (telecrane.export); C99, <math.h> only.
 */
#ifndef TC_REAL_H
#define TC_REAL_H

#include <math.h>

#ifdef TC_FLOAT
typedef float tc_real;
#define TC_R(x) ((float)(x))
#define TC_SIN sinf
#define TC_COS cosf
#define TC_SQRT sqrtf
#define TC_FABS fabsf
#define TC_EXP expf
#define TC_POW powf
#define TC_TANH tanhf
#define TC_FLOOR floorf
#else
typedef double tc_real;
#define TC_R(x) ((double)(x))
#define TC_SIN sin
#define TC_COS cos
#define TC_SQRT sqrt
#define TC_FABS fabs
#define TC_EXP exp
#define TC_POW pow
#define TC_TANH tanh
#define TC_FLOOR floor
#endif

#endif /* TC_REAL_H */
