-- wrk script: POST a small poly_fit job.
wrk.method = "POST"
wrk.body = '{"kind":"poly_fit","spec":{"x":[0,1,2,3,4],"y":{"a":[1,3,5,7,9]},"orders":[1,2]}}'
wrk.headers["Content-Type"] = "application/json"
