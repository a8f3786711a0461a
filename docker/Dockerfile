# Build and test jetsim in a clean Debian 12 image:
#   docker build -f docker/Dockerfile -t jetsim .   (from the project root)
#   docker run --rm -p 8080:8080 jetsim
FROM debian:bookworm
WORKDIR /src
COPY . /src
# run.sh/test.sh install the Debian packages they need when run as root
RUN ./test.sh
EXPOSE 8080
CMD ["./run.sh"]
