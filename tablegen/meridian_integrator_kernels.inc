// The lean N_Vector kernels of meridian_integrator.cpp, included twice there: in namespace `scalar`
// with MUNSAT_KERNEL = no-tree-vectorize (single integrations: vectors of 1 and 6 entries, where
// plain scalar loops beat the vectorised versions, whose run-time alias checks and remainder loops
// cost more than the arithmetic), and in namespace `vectorised` with MUNSAT_KERNEL empty
// (integrate_batch: 7N entries). The loops are element-wise (the one reduction, wrms_norm, is not
// reassociated by the compiler), so both instances give bitwise the same results.
// Leaner N_Vector kernels for the two tiny serial vectors (1 state, 6 quadratures), installed in
// their ops tables before CVODES clones its work vectors from them. CVODES calls these a few dozen
// times per step (the Nordsieck predictor alone does q(q+1)/2 linear sums per vector), and at these
// lengths the stock serial versions' special-case dispatch costs more than the arithmetic.
// linear_sum keeps N_VLinearSum_Serial's special cases (same roundings); the others are the plain
// element-wise formulas of the serial module.
MUNSAT_KERNEL void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  const double* yd = NV_DATA_S(y);
  double* zd = NV_DATA_S(z);
  if (a == 1.0 && b == 1.0) {  // the Nordsieck predictor's z[j-1] += z[j]
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
  } else if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}

MUNSAT_KERNEL double wrms_norm(N_Vector x, N_Vector w) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  const double* wd = NV_DATA_S(w);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

// Z[j] = a[j] x + Y[j], j < nvec.
MUNSAT_KERNEL int scale_add_multi(int nvec, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  for (int j = 0; j < nvec; ++j) {
    const double* yd = NV_DATA_S(Y[j]);
    double* zd = NV_DATA_S(Z[j]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[j] * xd[i] + yd[i];
  }
  return 0;
}

MUNSAT_KERNEL void scale(double c, N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}

MUNSAT_KERNEL void abs_value(N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::fabs(xd[i]);
}

MUNSAT_KERNEL void inverse(N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(x);
  const double* xd = NV_DATA_S(x);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

MUNSAT_KERNEL void constant(double c, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

// Z[j] = c[j] X[j], j < nvec.
MUNSAT_KERNEL int scale_vector_array(int nvec, double* c, N_Vector* X, N_Vector* Z) {
  const sunindextype n = NV_LENGTH_S(X[0]);
  for (int j = 0; j < nvec; ++j) {
    const double* xd = NV_DATA_S(X[j]);
    double* zd = NV_DATA_S(Z[j]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = c[j] * xd[i];
  }
  return 0;
}

// z = sum_j c[j] X[j], j < nvec (z may be X[0]).
MUNSAT_KERNEL int linear_combination(int nvec, double* c, N_Vector* X, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  double* zd = NV_DATA_S(z);
  for (sunindextype i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int j = 0; j < nvec; ++j) sum += c[j] * NV_DATA_S(X[j])[i];
    zd[i] = sum;
  }
  return 0;
}

void use_lean_kernels(N_Vector v) {
  v->ops->nvlinearsum = &linear_sum;
  v->ops->nvwrmsnorm = &wrms_norm;
  v->ops->nvscaleaddmulti = &scale_add_multi;
  v->ops->nvscale = &scale;
  v->ops->nvabs = &abs_value;
  v->ops->nvinv = &inverse;
  v->ops->nvconst = &constant;
  v->ops->nvscalevectorarray = &scale_vector_array;
  v->ops->nvlinearcombination = &linear_combination;
}

